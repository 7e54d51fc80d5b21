"""Run by test_reconstruct_modal.py inside a windowed Blender under Xvfb (not -b): imports the
synthetic scene's cloud, invokes infermod.reconstruct from a 3D view (the modal path: worker
thread, timer), then either presses Esc mid-run (argv "esc"), lets it finish ("finish"),
runs step mode rejecting the first candidate and accepting the rest with Enter ("step"), or
lets it finish and then turns Step Mode on in the Adjust Last Operation panel ("redo": the redo
returns at once and the step run goes modally, every candidate accepted with Enter).
Prints one "MODAL-RESULT ..." line for the test."""
import os
import sys
import time

import bpy

MODE, CLOUD = sys.argv[-1], sys.argv[-2]
ZIP = os.environ["INFERMOD_ADDON_ZIP"]
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
state = {"polls": 0, "keys": []}


def window():
    return bpy.context.window_manager.windows[0]


def press(key):
    window().event_simulate(type=key, value='PRESS')
    window().event_simulate(type=key, value='RELEASE')
    state["keys"].append(key)


def names():
    return sorted(o.name for o in bpy.data.objects) + sorted(c.name for c in bpy.data.collections)


def start():
    from test_reconstruct import make_templates
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.infermod.import_cloud(filepath=CLOUD)
    cloud = bpy.context.view_layer.objects.active
    coll = make_templates()
    bpy.context.view_layer.objects.active = cloud
    state["before"] = names()
    win = window()
    with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
        bpy.ops.ed.undo_push(message="infermod test scene")  # the scene above is one undo step
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    state["t0"] = time.perf_counter()
    with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
        state["invoke"] = bpy.ops.infermod.reconstruct('INVOKE_DEFAULT', collection=coll.name, step=MODE == "step")
    # Esc early: a fast machine must not finish first (the analysis and calibration alone take longer).
    bpy.app.timers.register(esc if MODE == "esc" else poll, first_interval=0.3 if MODE == "esc" else 0.5)


def result_collection():
    return next((c for c in bpy.data.collections if c.name.startswith("Reconstruction")), None)


def redo_with_step_mode():
    """The redo panel's edit: the last operation's Step Mode turned on, then Blender's redo."""
    state["first"] = sorted(o.get("infer_template", "?") for o in result_collection().objects)
    last = bpy.context.window_manager.operators[-1]
    last.properties.step = True
    win = window()
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    t = time.perf_counter()
    with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
        state["redo"] = bpy.ops.ed.undo_redo()
    state["redo_seconds"] = time.perf_counter() - t
    state["after_redo"] = result_collection() is not None  # the first result is undone at once
    state["t0"] = time.perf_counter()


def poll():
    """Waits for the result (step mode: answers each candidate) for at most 240 s."""
    state["polls"] += 1
    if MODE == "redo" and "redo" not in state:
        if result_collection() is not None:
            redo_with_step_mode()
        return 0.5
    if MODE == "redo" and any(o.name.startswith("infermod candidate") for o in bpy.data.objects):
        press('RET')
        return 0.5
    if result_collection() is not None and MODE == "finish" and "undone" not in state:
        record()
        win = window()
        with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
            bpy.ops.ed.undo()
        state["undone"] = None
        return 0.5
    if "undone" in state:  # one tick after Ctrl+Z: the scene is as before the run
        state["undone"] = names() == state["before"] or sorted(set(names()) ^ set(state["before"]))
        check()
        return None
    if result_collection() is not None or state["polls"] > 480:
        record()
        check()
        return None
    if MODE == "step" and any(o.name.startswith("infermod candidate") for o in bpy.data.objects):
        press('BACK_SPACE' if not state["keys"] else 'RET')
    return 0.5


def esc():
    state["mid"] = "running" if result_collection() is None else "finished"
    press('ESC')
    bpy.app.timers.register(after_esc, first_interval=0.5)


def after_esc():
    """Gives the worker 5 s to reach its next progress call and the operator to end."""
    state["polls"] += 1
    if state["polls"] < 10:
        return 0.5
    check()
    return None


def record():
    coll = result_collection()
    state["found"] = sorted(o.get("infer_template", "?") for o in coll.objects) if coll else []
    state["extra"] = sorted(set(names()) - set(state["before"]) - (
        ({coll.name} | {o.name for o in coll.objects}) if coll else set()))
    state["seconds"] = time.perf_counter() - state["t0"]


def check():
    if "found" not in state:
        record()
    if MODE == "redo":
        print("REDO-RESULT redo=%s redo_seconds=%.3f kept_after_redo=%s first=%s collections=%d"
              % (sorted(state.get("redo", [])), state.get("redo_seconds", -1.0), state.get("after_redo"),
                 ",".join(state.get("first", [])) or "-",
                 sum(c.name.startswith("Reconstruction") for c in bpy.data.collections)))
    print("MODAL-RESULT invoke=%s mid=%s seconds=%.2f found=%s keys=%s undone=%s extra=%s"
          % (sorted(state["invoke"]), state.get("mid"), state["seconds"], ",".join(state["found"]) or "-",
             ",".join(state["keys"]) or "-", state.get("undone"), state["extra"]))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(start, first_interval=0.5)
