"""The modal path of infermod.reconstruct (what the UI runs: worker thread, timer, Esc, step
keys). Needs a windowed Blender, so it starts one under Xvfb with --enable-event-simulate, as
test_pile_modal.py does (only from the Blender-executable run; the bpy module has no windows)."""
import os
import re
import sys

import pytest

from conftest import run_windowed

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import box_scene as scene  # noqa: E402


@pytest.fixture(scope="module")
def cloud_path(tmp_path_factory):
    return scene.make_scene(str(tmp_path_factory.mktemp("reconstruct_modal")))


def run_modal(mode, addon, addon_zip, cloud_path):
    return run_modal_result(run_windowed("reconstruct_modal_inner.py", [cloud_path, mode], addon, addon_zip, timeout=300))


def run_modal_result(out):
    m = re.search(r"MODAL-RESULT invoke=(\S+) mid=(\S+) seconds=(\S+) found=(\S+) keys=(\S+) undone=(.*?) extra=(.*)", out)
    assert m, out[-3000:]
    print("\nmodal run: %s s" % m.group(3))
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


def test_redo_with_step_mode_runs_modally(addon, addon_zip, cloud_path):
    """Issue 20: Step Mode turned on in the Adjust Last Operation panel works (it failed with
    "Step Mode needs Blender's window"), and the redo does not freeze the UI for the run: it
    returns at once, with the first result undone, and the step run goes on modally."""
    out = run_windowed("reconstruct_modal_inner.py", [cloud_path, "redo"], addon, addon_zip, timeout=300)
    m = re.search(r"REDO-RESULT redo=(\S+) redo_seconds=(\S+) kept_after_redo=(\S+) first=(\S+) collections=(\d+)", out)
    assert m, out[-3000:]
    invoke, _, found, keys, _undone, extra = run_modal_result(out)
    assert invoke == "['RUNNING_MODAL']" and m.group(1) == "['FINISHED']"
    print("\nredo returned in %s s" % m.group(2))
    assert float(m.group(2)) < 1.0          # the whole run takes several seconds
    assert m.group(3) == "False"            # the redo undid the first result before the new run
    first = sorted(m.group(4).split(","))
    assert first == sorted(n for n, *_ in scene.INSTANCES)
    # Every candidate accepted with Enter: the step run keeps what the automatic one found, in
    # one result collection.
    assert set(keys.split(",")) == {"RET"} and sorted(found.split(",")) == first
    assert m.group(5) == "1" and extra == "[]"
