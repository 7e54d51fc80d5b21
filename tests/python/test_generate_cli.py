"""`infermod generate` end to end: sidecar annotations, each curve source, outputs, clear errors."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from infermod import core

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("INFERMOD_CLI", os.path.join(REPO, "build", "native", "infermod"))
sys.path.insert(0, os.path.join(REPO, "blend_examples"))
import generate_templates  # noqa: E402

if not os.path.exists(CLI):
    pytest.skip("the infermod CLI is missing at %s: run `python3 build_addon.py` first" % CLI, allow_module_level=True)


def run(*args, ok=True):
    r = subprocess.run([CLI] + [str(a) for a in args], capture_output=True, text=True)
    if ok:
        assert r.returncode == 0, r.stderr
    return r


@pytest.fixture
def block_files(tmp_path):
    v, f, ann = generate_templates.block()
    obj = tmp_path / "block.obj"
    with open(obj, "w") as fh:
        fh.writelines("v %r %r %r\n" % tuple(map(float, p)) for p in v)
        fh.writelines("f %d %d %d\n" % tuple(t + 1) for t in f)
    side = tmp_path / "block.json"
    side.write_text(json.dumps(ann))
    return obj, side, len(v)


def test_generate_along_a_curve_file_writes_mesh_samples_and_stats(tmp_path, block_files):
    obj, side, _ = block_files
    curve = tmp_path / "curve.json"
    curve.write_text(json.dumps({"points": [[0, 0, 0], [6, 0, 0], [6, 6, 0]], "tilt": [0, 0, 0]}))
    out, samples, stats = tmp_path / "out.ply", tmp_path / "s.ply", tmp_path / "st.json"
    run("generate", "--template", obj, "--annotations", side, "--curve", curve, "--out", out,
        "--samples-out", samples, "--json", stats)
    m = core.read_mesh(str(out))
    v, f = m[0], m[1]
    q = core.mesh_quality(v, f, self_intersections=False)
    assert q["watertight"] and q["components"] == 1
    s = json.loads(stats.read_text())
    # Curve length 12, head 0.5, repeat 1, tail 0.5: n = floor(11 + 1/2) = 11.
    assert s["counts"]["repetitions"] == 11 and s["axis"] == "x"
    assert s["counts"]["mesh_faces"] == len(f)
    cloud = core.read_point_cloud(str(samples))
    assert cloud.normals is not None and len(cloud) > 1000


@pytest.mark.parametrize("source", [["--hilbert", "2"], ["--turtle", "12", "--seed", "3"], ["--random-walk", "4"]])
def test_generated_curves(tmp_path, block_files, source):
    obj, side, _ = block_files
    out = tmp_path / "out.ply"
    run("generate", "--template", obj, "--annotations", side, *source, "--out", out, "--sample-spacing", "0.08")
    v, f = core.read_mesh(str(out))[:2]
    assert core.mesh_quality(v, f, self_intersections=False)["watertight"]


def test_errors_name_the_problem(tmp_path, block_files):
    obj, side, nv = block_files
    out = tmp_path / "out.ply"
    r = run("generate", "--template", obj, "--annotations", side, "--hilbert", "2", "--turtle", "3", "--out", out, ok=False)
    assert r.returncode != 0 and "exactly one of" in r.stderr
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"repeat": [nv + 7]}))
    r = run("generate", "--template", obj, "--annotations", bad, "--hilbert", "2", "--out", out, ok=False)
    assert r.returncode == 1 and "names vertex %d" % (nv + 7) in r.stderr
    short = tmp_path / "short.json"
    short.write_text(json.dumps({"points": [[0, 0, 0], [1, 0, 0]]}))
    r = run("generate", "--template", obj, "--annotations", side, "--curve", short, "--out", out, ok=False)
    assert r.returncode == 1 and "shorter than one template" in r.stderr
    assert not out.exists()


def test_solid_faces_carries_the_template_faces(tmp_path, block_files):
    """--solid faces: the template's own triangles along the L, closed, with about the tiled
    template's face count (head and tail 384 triangles, 11 slabs of 512, plus the joint's cuts),
    far below the samples solid's; an unknown mode is refused by name."""
    obj, side, _ = block_files
    curve = tmp_path / "curve.json"
    curve.write_text(json.dumps({"points": [[0, 0, 0], [6, 0, 0], [6, 6, 0]]}))
    out, stats = tmp_path / "out.ply", tmp_path / "st.json"
    r = run("generate", "--template", obj, "--annotations", side, "--curve", curve, "--solid", "faces", "--out", out,
            "--json", stats)
    assert "template faces" in r.stdout
    v, f = core.read_mesh(str(out))[:2]
    assert core.mesh_quality(v, f, self_intersections=False)["watertight"]
    tiled = 2 * 384 + 11 * 512
    assert tiled <= len(f) <= 1.2 * tiled
    assert json.loads(stats.read_text())["counts"]["cut_triangles"] > 0
    r = run("generate", "--template", obj, "--annotations", side, "--curve", curve, "--solid", "crisp", "--out", out,
            ok=False)
    assert r.returncode != 0 and "--solid" in r.stderr and "crisp" in r.stderr
