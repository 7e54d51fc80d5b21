"""Run by test_analyze_modal.py inside a windowed Blender under Xvfb (not -b): invokes
infermod.analyze_template on a torus from a 3D view (the modal path: worker thread, timer), lets
it finish, then analyzes the same mesh synchronously (a script's execute()) and compares the
overlays. An app timer ticks every 0.02 s on the main thread meanwhile; the longest gap between
two ticks is how long the UI could not respond. Prints one "ANALYZE-RESULT ..." line."""
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ui_ticks import fresh_addon, gaps_until, positions_of, start_ticking, when_idle  # noqa: E402

TAG = "infermod_prior_overlay"
SAMPLES = 2000  # priors: enough work (a few seconds) for the UI's turns to be counted
state = {"ticks": [], "polls": 0}


def overlays():
    return sorted((o for o in bpy.data.objects if o.get(TAG)), key=lambda o: o[TAG])


def setup():
    fresh_addon()
    bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=48)
    bpy.context.view_layer.objects.active.name = "Ring"
    when_idle(state, start)


def start():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    start_ticking(state)
    state["t0"] = time.perf_counter()
    with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
        state["invoke"] = bpy.ops.infermod.analyze_template('INVOKE_DEFAULT', use_cache=False, samples=SAMPLES)
    state["at_once"] = len(overlays())  # 0: the analysis runs in the background
    bpy.app.timers.register(poll, first_interval=0.1)
    return None


def poll():
    state["polls"] += 1
    if len(overlays()) == 2 or state["polls"] > 1200:
        state["t1"] = time.perf_counter()
        modal = [positions_of(o) for o in overlays()]
        bpy.ops.infermod.analyze_template(use_cache=False, samples=SAMPLES)  # a script's synchronous run replaces them
        sync = [positions_of(o) for o in overlays()]
        state["same"] = len(modal) == len(sync) == 2 and all(np.array_equal(a, b) for a, b in zip(modal, sync))
        report()
        return None
    return 0.1


def report():
    ticks, gaps, working = gaps_until(state, state["t1"])
    print("ANALYZE-RESULT invoke=%s at_once=%d seconds=%.3f ticks=%d max_gap=%.3f working_gap=%.3f overlays=%d same=%s" % (
        sorted(state["invoke"]), state["at_once"], state["t1"] - state["t0"], ticks, float(np.max(gaps)),
        float(np.max(working)), len(overlays()), state["same"]))
    if os.environ.get("INFERMOD_TICKS"):
        print("TICKS", " ".join("%.2f" % (x - state["t0"]) for x in state["ticks"]))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(setup, first_interval=0.5)
