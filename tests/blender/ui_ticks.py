"""What the windowed modal scripts (import_modal_inner.py, analyze_modal_inner.py) share: a fresh
add-on, a main-thread timer whose gaps say how long the UI could not respond, and a wait until
a new window idles before the run is timed."""
import os
import time

import bpy
import numpy as np

#: Seconds between two ticks of the main-thread timer.
TICK = 0.02


def fresh_addon():
    """Installs and enables the zip named by INFERMOD_ADDON_ZIP and empties the scene."""
    bpy.ops.preferences.addon_install(filepath=os.environ["INFERMOD_ADDON_ZIP"], overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)


def positions_of(ob):
    a = np.empty(3 * len(ob.data.vertices), np.float32)
    ob.data.vertices.foreach_get("co", a)
    return a.reshape(-1, 3)


def start_ticking(state):
    """Records a time in state["ticks"] every TICK seconds until state has "t1"."""
    def tick():
        state["ticks"].append(time.perf_counter())
        return TICK if "t1" not in state else None
    bpy.app.timers.register(tick, first_interval=0.0)


def when_idle(state, then):
    """Calls then() once the window has drawn and idles (10 ticks in a row under 0.1 s apart, at
    most 120 s): a new window's first redraws in a software renderer take seconds, which would
    be counted against the run. The idle gap is kept as state["idle_gap"], the baseline."""
    times = [time.perf_counter()]

    def settle():
        times.append(time.perf_counter())
        gaps = np.diff(times[-11:])
        if (len(gaps) == 10 and gaps.max() < 0.1) or times[-1] - times[0] > 120:
            state["idle_gap"] = float(gaps.max())
            then()
            return None
        return TICK
    bpy.app.timers.register(settle, first_interval=TICK)


def gaps_until(state, end):
    """(all gaps, the gaps before the last) between the ticks up to end: the last gap of a run
    holds its hand-over (the result made on the main thread and drawn once)."""
    t = [x for x in state["ticks"] if x <= end]
    gaps = np.diff(t) if len(t) > 1 else np.array([float("nan")])
    working = gaps[:-1] if len(gaps) > 1 else np.array([float("nan")])
    return len(t), gaps, working
