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

ZIP = os.environ["INFERMOD_ADDON_ZIP"]
TICK = 0.02
TAG = "infermod_prior_overlay"
SAMPLES = 2000  # priors: enough work (a few seconds) for the UI's turns to be counted
state = {"ticks": [], "polls": 0}


def overlays():
    return sorted((o for o in bpy.data.objects if o.get(TAG)), key=lambda o: o[TAG])


def positions(ob):
    a = np.empty(3 * len(ob.data.vertices), np.float32)
    ob.data.vertices.foreach_get("co", a)
    return a.reshape(-1, 3)


def tick():
    state["ticks"].append(time.perf_counter())
    return TICK if "t1" not in state else None


def setup():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=48)
    bpy.context.view_layer.objects.active.name = "Ring"
    state["settle"] = [time.perf_counter()]
    bpy.app.timers.register(settle, first_interval=TICK)


def settle():
    """Waits until the window has drawn and idles (10 ticks in a row under 0.1 s apart, at most
    120 s), as import_modal_inner.py does: a new window's first redraws take seconds."""
    t = state["settle"]
    t.append(time.perf_counter())
    gaps = np.diff(t[-11:])
    if not ((len(gaps) == 10 and gaps.max() < 0.1) or t[-1] - t[0] > 120):
        return TICK
    start()
    return None


def start():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    bpy.app.timers.register(tick, first_interval=0.0)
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
        modal = [positions(o) for o in overlays()]
        bpy.ops.infermod.analyze_template(use_cache=False, samples=SAMPLES)  # a script's synchronous run replaces them
        sync = [positions(o) for o in overlays()]
        state["same"] = len(modal) == len(sync) == 2 and all(np.array_equal(a, b) for a, b in zip(modal, sync))
        report()
        return None
    return 0.1


def report():
    t = [x for x in state["ticks"] if x <= state["t1"]]
    gaps = np.diff(t) if len(t) > 1 else np.array([float("nan")])
    working = gaps[:-1] if len(gaps) > 1 else np.array([float("nan")])  # the last holds the hand-over
    print("ANALYZE-RESULT invoke=%s at_once=%d seconds=%.3f ticks=%d max_gap=%.3f working_gap=%.3f overlays=%d same=%s" % (
        sorted(state["invoke"]), state["at_once"], state["t1"] - state["t0"], len(t), float(np.max(gaps)),
        float(np.max(working)), len(overlays()), state["same"]))
    if os.environ.get("INFERMOD_TICKS"):
        print("TICKS", " ".join("%.2f" % (x - state["t0"]) for x in state["ticks"]))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(setup, first_interval=0.5)
