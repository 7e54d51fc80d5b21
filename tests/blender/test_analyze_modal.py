"""The modal path of infermod.analyze_template (issue 20: Analyze froze the UI for seconds). Needs
a windowed Blender, so it starts one under Xvfb with --enable-event-simulate, as the other modal
tests do (only from the Blender-executable run; the bpy module has no windows)."""
import re

from conftest import run_windowed


def test_analyze_runs_in_the_background_with_the_synchronous_result(addon, addon_zip):
    out = run_windowed("analyze_modal_inner.py", [], addon, addon_zip, timeout=300)
    m = re.search(r"ANALYZE-RESULT (.*)", out)
    assert m, out[-3000:]
    r = dict(kv.split("=", 1) for kv in m.group(1).split())
    print("\nmodal analyze: %s" % m.group(1))
    assert r["invoke"] == "['RUNNING_MODAL']" and r["at_once"] == "0"
    assert r["overlays"] == "2" and r["same"] == "True"  # the overlays of a script's run
    # The UI keeps its turns while the worker analyzes (a synchronous run is one gap as long as
    # the analysis).
    assert int(r["ticks"]) >= 5 and float(r["working_gap"]) < 0.5 * float(r["seconds"])
