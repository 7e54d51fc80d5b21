"""Run by test_generate_modal.py inside a windowed Blender under Xvfb (not -b): an annotated
lattice block and a curve, infermod.generate invoked from a 3D view (the modal path: the core
in a worker thread, a timer), then Ctrl+Z. Prints one "MODAL-RESULT ..." line for the test."""
import os
import sys

import bpy

ZIP = os.environ["INFERMOD_ADDON_ZIP"]
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
state = {"polls": 0}


def window():
    return bpy.context.window_manager.windows[0]


def names():
    return sorted(o.name for o in bpy.data.objects)


def generated():
    return [o.name for o in bpy.data.objects if o.get("infermod_generated")]


def guarded(fn):
    """A timer callback that quits Blender on an error (else the test waits for its timeout)."""
    def run():
        try:
            return fn()
        except Exception:
            import traceback
            traceback.print_exc(file=sys.stdout)
            print("MODAL-ERROR")
            sys.stdout.flush()
            bpy.ops.wm.quit_blender()
    return run


@guarded
def start():
    from test_generate import activate, lattice_block, poly_curve, positions
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    ob = lattice_block("gen block modal")
    p = positions(ob)
    ids = [i for i, x in enumerate(p[:, 0]) if 0.5 - 1e-5 <= x <= 1.5 + 1e-5]  # what annotate_repeat selects
    ob.vertex_groups.new(name="infer_repeat").add(ids, 1.0, 'REPLACE')
    curve = poly_curve("gen L curve modal", [(0, 0, 0), (6, 0, 0), (6, 6, 0)])
    bpy.context.view_layer.update()  # drops the removed objects from the view layer's list
    activate(ob, curve)
    state["before"] = names()
    win = window()
    with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
        bpy.ops.ed.undo_push(message="infermod test scene")  # the scene above is one undo step
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
        state["invoke"] = bpy.ops.infermod.generate('INVOKE_DEFAULT', sample_fraction=0.03, node_fraction=0.1)
    # the first tick: the result cannot be there yet (it is made on the main thread, later)
    state["at_invoke"] = generated()
    bpy.app.timers.register(poll, first_interval=0.2)


@guarded
def poll():
    """Waits up to 60 s for the generated object, then undoes it and checks one tick later."""
    state["polls"] += 1
    if "undone" in state:
        state["undone"] = names() == state["before"] or sorted(set(names()) ^ set(state["before"]))
        report()
        return None
    made = generated()
    if made or state["polls"] > 300:
        state["made"] = made
        win = window()
        with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
            bpy.ops.ed.undo()
        state["undone"] = None
    return 0.2


def report():
    print("MODAL-RESULT invoke=%s at_invoke=%s made=%s undone=%s"
          % (sorted(state["invoke"]), state["at_invoke"] or "-", ",".join(state["made"]) or "-", state["undone"]))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(start, first_interval=0.5)
