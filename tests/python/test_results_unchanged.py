"""Reconstruct's results do not move unnoticed. The quick harness's scenes (bench/reconstruct_guard.py
TEST_SCENES: mixed YCB clutter, the box and the notched box, the same clutter with 5% noise and
seen from one view, and the real bunny scan) are made by the CLI's pile and scan verbs and
reconstructed; every scene must give the objects of tests/data/reconstruct_reference.json, no
more, each within 5% of its diameter of the reference pose by `infermod eval`'s strict metric
(ADD over the template's symmetries). Not entry by entry: runs on an Intel Xeon and on an AMD EPYC
differ by up to 2e-5 in pose entries (floating point amplified by the ICPs) and may turn a can by
one of its symmetries; `bench/reconstruct_guard.py compare` keeps the bit-level check for two
binaries on one machine. A change that means to move results records a new reference
(`bench/reconstruct_guard.py run --scenes ... --out tests/data/reconstruct_reference.json`) and
says why in its commit."""
import json
import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("INFERMOD_CLI", os.path.join(REPO, "build", "native", "infermod"))
sys.path.insert(0, os.path.join(REPO, "bench"))
import reconstruct_guard as guard  # noqa: E402

REFERENCE = json.load(open(os.path.join(REPO, "tests", "data", "reconstruct_reference.json")))

if not os.path.exists(CLI):
    pytest.skip("the infermod CLI is missing at %s: run `python3 build_addon.py` first" % CLI, allow_module_level=True)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("guard"))
    keys = [k for k in guard.TEST_SCENES if os.path.isdir(guard.SHARED) or not guard.needs_shared(k)]
    guard.make_scenes(CLI, sizes=False, work=folder, keys=keys)
    return folder


@pytest.mark.parametrize("scene", guard.TEST_SCENES)
def test_the_same_objects_at_the_same_poses(scene, work):
    if guard.needs_shared(scene) and not os.path.isdir(guard.SHARED):
        pytest.skip("scene %s needs ../shared/data (the YCB meshes, the bunny), absent in a fresh clone" % scene)
    record = guard.run_scenes(CLI, [scene], work=work)
    reference = {"scenes": {scene: REFERENCE["scenes"][scene]}}
    problems = guard.strict_match_problems(CLI, reference, record, work=work)
    assert not problems, "; ".join(problems)
