"""The modal path of infermod.generate (what the UI runs: the core in a worker thread, a timer):
it returns at once, adds the object when the core is done, and Ctrl+Z removes it again. Needs a
windowed Blender (conftest.run_windowed). Esc mid-run is checked on Reconstruct, whose runs are
long enough to interrupt (test_reconstruct_modal.py), and the helper itself in test_modal_job.py."""
import re

from conftest import run_windowed


def test_modal_generate_adds_the_object_when_done_and_undo_removes_it(addon, addon_zip):
    out = run_windowed("generate_modal_inner.py", [], addon, addon_zip, timeout=120)
    m = re.search(r"MODAL-RESULT invoke=(\S+) at_invoke=(.*?) made=(.*?) undone=(.*)", out)
    assert m, out[-3000:]
    invoke, at_invoke, made, undone = m.groups()
    assert invoke == "['RUNNING_MODAL']" and at_invoke == "-"
    assert made == "gen block modal generated"
    assert undone.strip() == "True"
