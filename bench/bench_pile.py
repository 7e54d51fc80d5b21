"""Pile benchmark (issue 8): the 30-object heap of tests/blender/test_pile.py (28 boxes, a torus,
a solid bent pipe) piled by infermod's insertion (batches above the heap top, run to rest) against
Blender's plain CONVEX_HULL baseline (every object an active convex hull, all dropped at once from
a jittered column, a fixed number of frames), in the same Blender run.

    blender -b --factory-startup --python-exit-code 1 --python bench/bench_pile.py -- \
        [--zip dist/infermod-0.1.0.zip] [--frames 250] [--markdown bench/out/pile.md]

With --window, instead: 10 objects (8 boxes, the torus, the pipe; convex hulls, dropped one by
one) piled headless here and by the operator invoked in a windowed Blender under Xvfb (the modal
run a user gets: the viewport redrawn while it steps), each from a fresh scene, with the objects'
final positions compared:

    blender -b --factory-startup --python-exit-code 1 --python bench/bench_pile.py -- --window \
        [--zip dist/infermod-0.1.0.zip] [--markdown bench/out/pile_window.md]

The add-on's pile modules are imported from the zip (unpacked into a temporary folder), so
CoACD comes from the wheel the zip ships. Columns: wall time (CoACD time included where
decomposition is used), simulated frames, whether the heap came to rest (every object slower
than 0.05 m/s for 10 frames), objects still moving at the end, the lowest vertex (ground z = 0),
and the heap's height.
"""
import argparse
import importlib
import math
import os
import sys
import tempfile
import time
import zipfile

import bpy
import numpy as np
from mathutils import Vector

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(REPO, "tests", "blender"))
from common import git_revision, machine  # noqa: E402


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="bench_pile.py")
    ap.add_argument("--zip", default=os.path.join(REPO, "dist", "infermod-0.1.0.zip"))
    ap.add_argument("--frames", type=int, default=250, help="baseline frames (also the per-batch limit)")
    ap.add_argument("--markdown", default="")
    ap.add_argument("--window", action="store_true", help="windowed against headless, 10 objects")
    ap.add_argument("--window-child", default="", help=argparse.SUPPRESS)  # the windowed side writes here
    return ap.parse_args(argv)


def load_pile(zip_path):
    root = tempfile.mkdtemp(prefix="infermod-bench-pile-")
    with zipfile.ZipFile(zip_path) as zf:
        zf.extractall(root)
    sys.path.insert(0, root)
    return (importlib.import_module("infermod.blender.pile.sim"),
            importlib.import_module("infermod.blender.pile.logic"),
            importlib.import_module("infermod.blender.pile.decompose"))


def fresh_heap():
    import test_pile  # the test's own mesh builders: the same 30 objects
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)
    if bpy.context.scene.rigidbody_world is not None:
        bpy.ops.rigidbody.world_remove()
    return test_pile.heap_objects()


def lowest(objs):
    return min(min((o.matrix_world @ v.co).z for v in o.data.vertices) for o in objs)


def highest(objs):
    return max(max((o.matrix_world @ v.co).z for v in o.data.vertices) for o in objs)


def baseline(sim, logic, frames):
    """Blender's plain set-up: CONVEX_HULL for all, Blender's default 10 substeps and 10 solver
    iterations, one drop of everything, `frames` frames."""
    objs, _, _ = fresh_heap()
    sc = bpy.context.scene
    rng = np.random.default_rng(1)
    eul = logic.random_rotations(len(objs), 1)
    for i, (o, e) in enumerate(zip(objs, eul)):  # a jittered 3 x 3 column above the ground
        o.rotation_euler = e
        o.location = Vector((0.8 * (i % 3 - 1) + rng.uniform(-0.1, 0.1),
                             0.8 * ((i // 3) % 3 - 1) + rng.uniform(-0.1, 0.1), 1.0 + 0.8 * (i // 9)))
    ground = sim.add_ground(sc, 0.0, 10.0)
    bpy.context.view_layer.update()
    t0 = time.perf_counter()
    st = sim.Settings(frame_limit=frames, substeps=10, iterations=10)  # Blender's defaults
    sim.setup_world(sc, st)
    sim.add_rigid_bodies(sc, objs, 'ACTIVE')
    sim.add_rigid_bodies(sc, [ground], 'PASSIVE')
    ground.rigid_body.collision_shape = 'BOX'
    for o in objs:
        o.rigid_body.collision_shape = 'CONVEX_HULL'
    radii = np.array([0.5 * max(o.dimensions) for o in objs])
    fps = sc.render.fps / sc.render.fps_base
    sc.frame_set(1)
    prev = np.array([np.array(o.matrix_world) for o in objs])
    tracker = logic.RestTracker(0.05, 10)
    rest_at = None
    for f in range(2, frames + 1):
        sc.frame_set(f)
        cur = np.array([np.array(o.matrix_world) for o in objs])
        sp = logic.speeds(prev, cur, radii, 1.0 / fps)
        prev = cur
        if tracker.update(sp) and rest_at is None:
            rest_at = f
    poses = {o: o.matrix_world.copy() for o in objs}
    sim.remove_world(sc)
    for o in objs:
        o.matrix_world = poses[o]
    secs = time.perf_counter() - t0
    moving = int(np.sum(sp >= 0.05))
    return dict(method="Blender CONVEX_HULL, all at once, %d frames" % frames, seconds=secs,
                frames=frames - 1, at_rest=rest_at is not None, moving=moving,
                low=lowest(objs), high=highest(objs))


def infermod(sim, logic, decompose, frames, concave_shape, batch):
    objs, torus, pipe = fresh_heap()
    torus["infermod_shape"] = concave_shape
    pipe["infermod_shape"] = concave_shape
    t0 = time.perf_counter()
    job = sim.Job(bpy.context, objs, sim.Settings(frame_limit=frames, seed=1), mode='PILE', batch_size=batch)
    res = job.run()
    secs = time.perf_counter() - t0
    label = "infermod.pile, batches of %d, boxes hull, torus+pipe %s" % (batch, concave_shape.lower())
    if concave_shape == 'DECOMPOSE' and res.fell_back:
        label += " (CoACD missing: hull)"
    return dict(method=label, seconds=secs, frames=res.frames, at_rest=res.at_rest,
                moving=0 if res.at_rest else -1, low=lowest(objs), high=highest(objs))


WINDOW_OBJECTS = 10


def window_heap():
    """The --window scene: the first 10 objects of the 30-object heap (8 boxes, torus, pipe)."""
    objs, torus, pipe = fresh_heap()
    keep = objs[:7] + [torus] + objs[8:9] + [pipe]
    for o in objs:
        if o not in keep:
            me = o.data
            bpy.data.objects.remove(o)
            bpy.data.meshes.remove(me)
    return keep


WINDOW_OPTIONS = dict(batch_size=1, frame_limit=250, seed=1)


def window_headless(sim):
    objs = window_heap()
    t0 = time.perf_counter()
    st = sim.Settings(frame_limit=WINDOW_OPTIONS["frame_limit"], seed=WINDOW_OPTIONS["seed"])
    res = sim.Job(bpy.context, objs, st, mode='PILE', batch_size=WINDOW_OPTIONS["batch_size"]).run()
    return time.perf_counter() - t0, res.frames, {o.name: tuple(o.matrix_world.translation) for o in objs}


def window_child(zip_path, out_path):
    """Runs in the windowed Blender: installs the zip (sandboxed user folders), invokes Pile from
    the 3D view, writes its wall time, frames and final positions to out_path, quits."""
    import json

    state = {}

    def start():
        bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
        bpy.ops.preferences.addon_enable(module="infermod")
        objs = window_heap()
        coll = bpy.data.collections.new("bench pile")
        for o in objs:
            coll.objects.link(o)
        state["objs"] = [o.name for o in objs]
        win = bpy.context.window_manager.windows[0]
        area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
        ops = importlib.import_module("infermod.blender.operators.pile")
        state["ops"] = ops
        state["t0"] = time.perf_counter()
        with bpy.context.temp_override(window=win, area=area, region=area.regions[-1]):
            state["invoke"] = bpy.ops.infermod.pile('INVOKE_DEFAULT', collection=coll.name, **WINDOW_OPTIONS)
        bpy.app.timers.register(poll, first_interval=0.2)

    def poll():
        if state["ops"].last_result is None and time.perf_counter() - state["t0"] < 1800:
            return 0.1
        secs = time.perf_counter() - state["t0"]
        r = state["ops"].last_result
        with open(out_path, "w") as f:
            json.dump(dict(seconds=secs, frames=r.frames if r else -1, invoke=sorted(state["invoke"]),
                           positions={n: tuple(bpy.data.objects[n].matrix_world.translation)
                                      for n in state["objs"]}), f)
        bpy.ops.wm.quit_blender()

    bpy.app.timers.register(start, first_interval=1.0)


def window_compare(a, sim):
    import json
    import shutil
    import subprocess

    headless_s, frames, positions = window_headless(sim)
    root = tempfile.mkdtemp(prefix="infermod-bench-window-")
    out = os.path.join(root, "window.json")
    env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(root, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(root, "config"))
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", bpy.app.binary_path, "--factory-startup",
           "--python", os.path.abspath(__file__), "--", "--zip", os.path.abspath(a.zip), "--window-child", out]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=3600)
    wall = time.perf_counter() - t0
    try:
        w = json.load(open(out))
    finally:
        shutil.rmtree(root, ignore_errors=True)
    moved = max(float(np.linalg.norm(np.subtract(w["positions"][n], p))) for n, p in positions.items())
    lines = ["Pile in the window against headless: %d objects (8 boxes, torus, pipe; convex hulls, batches of 1, "
             "frame limit 250); Blender %s; %s; rev %s" % (WINDOW_OBJECTS, bpy.app.version_string, machine(),
                                                          git_revision()), "",
             "| run | pile s | frames |", "|---|---|---|",
             "| headless (`-b`, execute) | %.2f | %d |" % (headless_s, frames),
             "| windowed (Xvfb 1280x720, INVOKE_DEFAULT from the 3D view) | %.2f | %d |" % (w["seconds"], w["frames"]),
             "", "Windowed / headless: %.2f. Largest difference in final position: %.4f m. Windowed Blender "
             "process wall time (start-up and add-on install included): %.1f s."
             % (w["seconds"] / headless_s, moved, wall)]
    return "\n".join(lines)


def main():
    a = args()
    if a.window_child:
        return window_child(a.zip, a.window_child)
    sim, logic, decompose = load_pile(a.zip)
    if a.window:
        text = window_compare(a, sim)
        print(text)
        if a.markdown:
            with open(a.markdown, "w") as f:
                f.write(text + "\n")
        return
    rows = [baseline(sim, logic, a.frames),
            infermod(sim, logic, decompose, a.frames, 'CONVEX_HULL', 6),
            infermod(sim, logic, decompose, a.frames, 'DECOMPOSE', 6),
            infermod(sim, logic, decompose, a.frames, 'DECOMPOSE', 1)]
    lines = ["Pile, 30 objects (28 boxes, torus, bent pipe); Blender %s; %s; rev %s"
             % (bpy.app.version_string, machine(), git_revision()), "",
             "| method | time (s) | frames | at rest | moving at end | lowest z | heap height |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        moving = "n/a" if r["moving"] < 0 else str(r["moving"])
        lines.append("| %s | %.2f | %d | %s | %s | %.3f | %.2f |" % (
            r["method"], r["seconds"], r["frames"], "yes" if r["at_rest"] else "no", moving, r["low"], r["high"]))
    text = "\n".join(lines)
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text + "\n")


main()
