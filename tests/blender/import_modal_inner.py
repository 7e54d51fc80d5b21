"""Run inside a windowed Blender under Xvfb (not -b) by test_import_modal.py and by
bench/bench_blender_import.py --window: imports CLOUD (a PLY without normals, so the import
estimates and orients them) the way the UI does, and prints one "IMPORT-RESULT ..." line.

argv after "--": CLOUD MODE, where MODE is
- "finish": invoke with the file named (as a drag and drop does), let it finish, then import
  the same file synchronously (a script's execute(), today's import) and compare the two;
- "browser": invoke without a file, so the file browser opens, then press its Import button
  (file.execute), which must start the same background run;
- "esc": invoke with the file named and press Esc while it runs.

While the import runs, an app timer ticks every 0.02 s on the main thread; the longest gap
between two ticks is how long the UI could not respond (a synchronous import is one gap as long
as the import)."""
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ui_ticks import fresh_addon, gaps_until, positions_of, start_ticking, when_idle  # noqa: E402

CLOUD, MODE = sys.argv[-2], sys.argv[-1]
state = {"ticks": [], "polls": 0}


def window():
    return bpy.context.window_manager.windows[0]


def clouds():
    return [o for o in bpy.data.objects if o.type == 'MESH' and o.name.startswith(os.path.splitext(os.path.basename(CLOUD))[0])]


def normals_of(ob):
    a = np.empty(3 * len(ob.data.vertices), np.float32)
    ob.data.attributes["infer_normal"].data.foreach_get("vector", a)
    return a.reshape(-1, 3)


def setup():
    fresh_addon()
    state["before"] = sorted(o.name for o in bpy.data.objects)
    when_idle(state, start)


def start():
    win = window()
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    start_ticking(state)
    state["t0"] = time.perf_counter()
    with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
        if MODE == "browser":
            state["invoke"] = bpy.ops.infermod.import_cloud('INVOKE_DEFAULT')
        else:
            state["invoke"] = bpy.ops.infermod.import_cloud('INVOKE_DEFAULT', filepath=CLOUD)
    bpy.app.timers.register(confirm_browser if MODE == "browser" else esc if MODE == "esc" else poll,
                            first_interval=0.5 if MODE == "browser" else 0.3 if MODE == "esc" else 0.1)


def confirm_browser():
    """Names the file in the open file browser and presses its Import button."""
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            if area.type == 'FILE_BROWSER':
                params = area.spaces.active.params
                params.directory = os.path.dirname(CLOUD).encode()
                params.filename = os.path.basename(CLOUD)
                state["t0"] = time.perf_counter()
                # Enter over the file list, as a user confirms (calling file.execute in a
                # temp_override of this window crashed 3.4 when the window closed under it).
                region = next(r for r in area.regions if r.type == 'WINDOW')
                x, y = region.x + region.width // 2, region.y + region.height // 2
                win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
                win.event_simulate(type='RET', value='PRESS', x=x, y=y)
                win.event_simulate(type='RET', value='RELEASE', x=x, y=y)
                state["confirm"] = "enter"
                state["confirmed_running"] = not clouds()  # nothing yet: the import runs in the background
                bpy.app.timers.register(poll, first_interval=0.1)
                return None
    state["polls"] += 1
    if state["polls"] > 20:
        state["confirm"] = "no file browser opened"
        report()
        return None
    return 0.5


def poll():
    state["polls"] += 1
    if clouds():
        state["t1"] = time.perf_counter()
        modal = clouds()[0]
        state["points"] = len(modal.data.vertices)
        if MODE == "finish":  # today's synchronous import of the same file, to compare
            p, n = positions_of(modal), normals_of(modal)
            ts = time.perf_counter()
            bpy.ops.infermod.import_cloud(filepath=CLOUD)
            state["sync_seconds"] = time.perf_counter() - ts
            sync = next(o for o in clouds() if o != modal)
            order = np.lexsort(p.T)
            sync_order = np.lexsort(positions_of(sync).T)
            state["same"] = bool(np.array_equal(p[order], positions_of(sync)[sync_order]) and
                                 np.array_equal(n[order], normals_of(sync)[sync_order]))
        report()
        return None
    if state["polls"] > 3000:
        report()
        return None
    return 0.1


def esc():
    state["mid"] = "running" if not clouds() else "finished"
    window().event_simulate(type='ESC', value='PRESS')
    window().event_simulate(type='ESC', value='RELEASE')
    bpy.app.timers.register(after_esc, first_interval=0.5)


def after_esc():
    """Gives the worker 5 s to reach its next progress call and the operator to end."""
    state["polls"] += 1
    if state["polls"] < 10:
        return 0.5
    state["t1"] = time.perf_counter()
    report()
    return None


def report():
    # The last gap holds the hand-over: the mesh is made on the main thread (bpy allows no
    # other), and the window draws it once.
    ticks, gaps, working = gaps_until(state, state.get("t1", float("inf")))
    extra = sorted({o.name for o in bpy.data.objects} - set(state["before"]))
    print("IMPORT-RESULT invoke=%s confirm=%s background=%s mid=%s seconds=%.3f points=%s max_gap=%.3f working_gap=%.3f idle_gap=%.3f ticks=%d same=%s "
          "sync_seconds=%s objects=%s" % (
              sorted(state.get("invoke", ())), str(state.get("confirm", "-")).replace(" ", "_"),
              state.get("confirmed_running", "-"),
              state.get("mid", "-"), state.get("t1", time.perf_counter()) - state["t0"], state.get("points", "-"),
              float(np.max(gaps)), float(np.max(working)), state.get("idle_gap", float("nan")), ticks, state.get("same", "-"),
              "%.3f" % state["sync_seconds"] if "sync_seconds" in state else "-", ",".join(extra) or "-"))
    if os.environ.get("INFERMOD_TICKS"):
        print("TICKS", " ".join("%.2f" % (x - state["t0"]) for x in state["ticks"]))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(setup, first_interval=0.5)
