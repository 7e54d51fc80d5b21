"""The modal path of infermod.pile (what the UI runs): Esc mid-run leaves the scene unchanged,
and an uninterrupted run finishes with the objects moved and no rigid-body world left.
Needs a windowed Blender, so it starts one under Xvfb with --enable-event-simulate (only from
the Blender-executable run; the bpy module has no windows)."""
import os
import re
import shutil
import subprocess
import tempfile

import bpy
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


def run_modal(mode, addon_zip):
    if not bpy.app.binary_path or not os.path.basename(bpy.app.binary_path).startswith("blender"):
        pytest.skip("needs a Blender executable (the bpy module has no windows)")
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run is not installed")
    root = tempfile.mkdtemp(prefix="infermod-modal-")
    env = dict(os.environ, INFERMOD_ADDON_ZIP=addon_zip,
               BLENDER_USER_SCRIPTS=os.path.join(root, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(root, "config"))
    try:
        out = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", bpy.app.binary_path,
                              "--factory-startup", "--enable-event-simulate", "--python",
                              os.path.join(HERE, "pile_modal_inner.py"), "--", mode],
                             env=env, capture_output=True, text=True, timeout=120).stdout
    finally:
        shutil.rmtree(root, ignore_errors=True)
    m = re.search(r"MODAL-RESULT invoke=(\S+) mid_world=(\S+) world=(\S+) moved=(\S+) extra=(.*)", out)
    assert m, out[-2000:]
    return m.group(1), m.group(2), m.group(3), float(m.group(4)), m.group(5).strip()


def test_modal_escape_restores_the_scene(addon, addon_zip):
    if addon[1] != "legacy":
        pytest.skip("the windowed helper installs the zip as a legacy add-on")
    invoke, mid_world, world, moved, extra = run_modal("esc", addon_zip)
    assert invoke == "['RUNNING_MODAL']"
    assert mid_world == "True"          # Esc came mid-simulation
    assert world == "False" and moved < 1e-6 and extra == "[]"


def test_modal_run_finishes(addon, addon_zip):
    if addon[1] != "legacy":
        pytest.skip("the windowed helper installs the zip as a legacy add-on")
    invoke, _, world, moved, extra = run_modal("finish", addon_zip)
    assert invoke == "['RUNNING_MODAL']"
    assert world == "False" and moved > 1.0 and extra == "[]"
