"""The modal path of infermod.pile (what the UI runs): Esc mid-run leaves the scene unchanged,
and an uninterrupted run finishes with the objects moved and no rigid-body world left.
Needs a windowed Blender, so it starts one under Xvfb with --enable-event-simulate (only from
the Blender-executable run; the bpy module has no windows)."""
import re

from conftest import run_windowed


def run_modal(mode, addon, addon_zip):
    out = run_windowed("pile_modal_inner.py", [mode], addon, addon_zip, timeout=120)
    m = re.search(r"MODAL-RESULT invoke=(\S+) mid_world=(\S+) world=(\S+) moved=(\S+) extra=(.*)", out)
    assert m, out[-2000:]
    return m.group(1), m.group(2), m.group(3), float(m.group(4)), m.group(5).strip()


def test_modal_escape_restores_the_scene(addon, addon_zip):
    invoke, mid_world, world, moved, extra = run_modal("esc", addon, addon_zip)
    assert invoke == "['RUNNING_MODAL']"
    assert mid_world == "True"          # Esc came mid-simulation
    assert world == "False" and moved < 1e-6 and extra == "[]"


def test_modal_run_finishes(addon, addon_zip):
    invoke, _, world, moved, extra = run_modal("finish", addon, addon_zip)
    assert invoke == "['RUNNING_MODAL']"
    assert world == "False" and moved > 1.0 and extra == "[]"
