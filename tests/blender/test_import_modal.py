"""The modal path of infermod.import_cloud (what the UI runs when normals are estimated: a worker
thread, the status bar, Esc). Needs a windowed Blender, so it starts one under Xvfb with
--enable-event-simulate (only from the Blender-executable run; the bpy module has no windows).
Speed is measured by bench/bench_blender_import.py --window, not asserted here."""
import re

import numpy as np
import pytest

from conftest import run_windowed

N = 100_000


@pytest.fixture(scope="module")
def cloud_path(tmp_path_factory):
    """A sphere's points without normals, so the import estimates and orients them."""
    rng = np.random.default_rng(3)
    d = rng.normal(size=(N, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    path = str(tmp_path_factory.mktemp("import_modal") / "sphere.ply")
    header = "ply\nformat binary_little_endian 1.0\nelement vertex %d\n%send_header\n" % (
        N, "".join("property float %s\n" % a for a in "xyz"))
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        (0.5 * d + 0.1).astype("<f4").tofile(f)
    return path


def run_modal(mode, addon, addon_zip, cloud_path):
    out = run_windowed("import_modal_inner.py", [cloud_path, mode], addon, addon_zip, timeout=300)
    m = re.search(r"IMPORT-RESULT (.*)", out)
    assert m, out[-3000:]
    fields = dict(kv.split("=", 1) for kv in m.group(1).split())
    print("\nmodal import %s: %s" % (mode, m.group(1)))
    return fields


def test_modal_import_equals_the_synchronous_import_and_leaves_the_ui_its_turns(addon, addon_zip, cloud_path):
    r = run_modal("finish", addon, addon_zip, cloud_path)
    assert r["invoke"] == "['RUNNING_MODAL']"
    assert int(r["points"]) == N
    assert r["same"] == "True"  # positions and normals equal to a script's (synchronous) import
    # A synchronous import is one UI gap as long as the import; the modal one gives the UI
    # many turns while its worker runs (the gaps there are redraws of a software-rendered
    # window). The last gap is the hand-over (the mesh made on the main thread, then drawn
    # once): about 0.5 s of a 1 s import here, 1.25 of 2 with the fuzzers beside it, so it is
    # only held below the whole import.
    assert int(r["ticks"]) >= 5 and float(r["working_gap"]) < 0.5 * float(r["seconds"])
    assert float(r["max_gap"]) < float(r["seconds"])


def test_modal_import_escape_leaves_the_scene_unchanged(addon, addon_zip, cloud_path):
    r = run_modal("esc", addon, addon_zip, cloud_path)
    assert r["invoke"] == "['RUNNING_MODAL']"
    assert r["mid"] == "running"  # Esc came mid-import
    assert r["objects"] == "-"


def test_file_browser_import_runs_in_the_background(addon, addon_zip, cloud_path):
    r = run_modal("browser", addon, addon_zip, cloud_path)
    assert r["invoke"] == "['RUNNING_MODAL']"  # the file browser
    assert r["background"] == "True"  # Enter in the browser returned before the cloud existed
    assert int(r["points"]) == N
