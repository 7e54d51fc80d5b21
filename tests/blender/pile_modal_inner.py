"""Run by test_pile_modal.py inside a windowed Blender under Xvfb (not -b): invokes
infermod.pile from a 3D view (the modal path), then either presses Esc mid-run (argv "esc")
or lets it finish (argv "finish"), and prints one "MODAL-RESULT ..." line for the test."""
import os
import sys

import bpy

MODE = sys.argv[-1]
ZIP = os.environ["INFERMOD_ADDON_ZIP"]
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
state = {}


def start():
    from test_pile import make_box
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    obs = [make_box("ModalBox%d" % i, 0.3, (i, 0, 3)) for i in range(8)]
    bpy.context.view_layer.update()
    state["before"] = {o.name: o.matrix_world.copy() for o in obs}
    for o in obs:
        o.select_set(True)
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
        state["invoke"] = bpy.ops.infermod.pile('INVOKE_DEFAULT', batch_size=1 if MODE == "esc" else 4,
                                                frame_limit=200)
    state["polls"] = 0
    # Esc as soon as the simulation is seen running (a fixed delay let a fast machine finish
    # first); "finish" polls until it is done.
    bpy.app.timers.register(esc if MODE == "esc" else wait, first_interval=0.05 if MODE == "esc" else 1.5)


def wait():
    """Polls until the run has finished (no rigid-body world) or 60 s have passed."""
    state["polls"] += 1
    if bpy.context.scene.rigidbody_world is None or state["polls"] > 60:
        check()
        return None
    return 1.0


def esc():
    """Presses Esc once the run's rigid-body world exists (polled every 50 ms, up to 10 s)."""
    state["polls"] += 1
    if bpy.context.scene.rigidbody_world is None and state["polls"] < 200:
        return 0.05
    state["mid_world"] = bpy.context.scene.rigidbody_world is not None
    win = bpy.context.window_manager.windows[0]
    win.event_simulate(type='ESC', value='PRESS')
    win.event_simulate(type='ESC', value='RELEASE')
    bpy.app.timers.register(check, first_interval=0.5)


def check():
    sc = bpy.context.scene
    moved = max((sc.objects[n].matrix_world.translation - m.translation).length
                for n, m in state["before"].items())
    extra = sorted(o.name for o in bpy.data.objects if o.name not in state["before"])
    print("MODAL-RESULT invoke=%s mid_world=%s world=%s moved=%.6f extra=%s"
          % (sorted(state["invoke"]), state.get("mid_world"), sc.rigidbody_world is not None, moved, extra))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(start, first_interval=0.5)
