"""The modal path of infermod.reconstruct (what the UI runs: worker thread, timer, Esc, step
keys). Needs a windowed Blender, so it starts one under Xvfb with --enable-event-simulate, as
test_pile_modal.py does (only from the Blender-executable run; the bpy module has no windows)."""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import bpy
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import box_scene as scene  # noqa: E402


@pytest.fixture(scope="module")
def cloud_path(tmp_path_factory):
    return scene.make_scene(str(tmp_path_factory.mktemp("reconstruct_modal")))


def run_modal(mode, addon, addon_zip, cloud_path):
    if not bpy.app.binary_path or not os.path.basename(bpy.app.binary_path).startswith("blender"):
        pytest.skip("needs a Blender executable (the bpy module has no windows)")
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run is not installed")
    if addon[1] != "legacy":
        pytest.skip("the windowed helper installs the zip as a legacy add-on")
    root = tempfile.mkdtemp(prefix="infermod-modal-")
    env = dict(os.environ, INFERMOD_ADDON_ZIP=addon_zip,
               BLENDER_USER_SCRIPTS=os.path.join(root, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(root, "config"))
    try:
        out = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", bpy.app.binary_path,
                              "--factory-startup", "--enable-event-simulate", "--python",
                              os.path.join(HERE, "reconstruct_modal_inner.py"), "--", cloud_path, mode],
                             env=env, capture_output=True, text=True, timeout=300).stdout
    finally:
        shutil.rmtree(root, ignore_errors=True)
    m = re.search(r"MODAL-RESULT invoke=(\S+) mid=(\S+) seconds=(\S+) found=(\S+) keys=(\S+) undone=(.*?) extra=(.*)", out)
    assert m, out[-3000:]
    print("\nmodal %s: %s s" % (mode, m.group(3)))
    return m.group(1), m.group(2), m.group(4), m.group(5), m.group(6), m.group(7).strip()


def test_modal_escape_leaves_the_scene_unchanged(addon, addon_zip, cloud_path):
    invoke, mid, found, _keys, _undone, extra = run_modal("esc", addon, addon_zip, cloud_path)
    assert invoke == "['RUNNING_MODAL']"
    assert mid == "running"  # Esc came mid-run
    assert found == "-" and extra == "[]"


def test_modal_run_finishes_and_undo_restores_the_scene(addon, addon_zip, cloud_path):
    invoke, _, found, _keys, undone, extra = run_modal("finish", addon, addon_zip, cloud_path)
    assert invoke == "['RUNNING_MODAL']"
    assert sorted(found.split(",")) == sorted(n for n, *_ in scene.INSTANCES) and extra == "[]"
    assert undone == "True"


def test_modal_step_mode_reject_then_accept(addon, addon_zip, cloud_path):
    invoke, _, found, keys, _undone, extra = run_modal("step", addon, addon_zip, cloud_path)
    assert invoke == "['RUNNING_MODAL']"
    keys = keys.split(",")
    assert keys[0] == "BACK_SPACE" and set(keys[1:]) == {"RET"}
    # the rejected candidate is not kept; every accepted one is, and no candidate is left over
    assert len(found.split(",")) == keys.count("RET") >= len(scene.INSTANCES) - 1
    assert extra == "[]"
