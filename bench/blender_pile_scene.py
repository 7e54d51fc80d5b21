"""A physically settled pile for the benchmark harness: drops template instances with Blender's
rigid bodies (CONVEX_HULL shapes) onto a ground plane at z = 0 and writes the same SCENE.json as
`infermod pile` (docs/formats.md), with each pose the object's final matrix_world including the
template-to-object scale.

    blender -b --factory-startup --python-exit-code 1 --python bench/blender_pile_scene.py -- \
        --template box=box.obj --template can=can.obj --count 20 [--mix box:1,can:3] \
        [--scale-range 0.9,1.1] [--seed 1] [--frames 1500] --out SCENE.json

Templates are read from .obj files by this script (v and f records), so no importer changes the
axes. Small objects are simulated in units scaled so that the mean diameter is about 1 (Bullet
behaves best there) and the poses are scaled back. Each object is simulated as the convex hull of
its mesh (what the CONVEX_HULL shape collides with anyway, at a fraction of the vertices).

To make a compact pile rather than a scattered layer, the objects start inside a bin of four
animated passive walls (floor area = the objects' bounding-circle areas / --layers, at least
--bin-width largest radii half-width), each in its bounding sphere stacked greedily as low as the
spheres below allow (so nothing interpenetrates at the start), with random rotations (seeded).
They fall and settle for --bin-frames frames, then the walls are lifted clear over
--lift-seconds, and the simulation runs until every object's speed stays under --rest-speed
(mean diameters per second) and --rest-angular (rad/s) for half a second, or until --frames.
Blender exposes no rolling friction, so strong angular damping (--angular-damping 0.95) stands in
for it; without it cans roll away from the heap. The summary (objects still moving, frames, heap
size) is printed and stored under "settle" in SCENE.json.
"""
import argparse
import json
import math
import os
import random
import sys

import bmesh
import bpy
from mathutils import Matrix, Quaternion, Vector


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="blender_pile_scene.py")
    ap.add_argument("--template", action="append", required=True, help="NAME=PATH.obj (repeat)")
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--mix", default="", help="NAME:WEIGHT,... (default equal)")
    ap.add_argument("--scale-range", default="1,1")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--frames", type=int, default=1500, help="frame limit (24 fps)")
    ap.add_argument("--layers", type=float, default=3.0,
                    help="the bin's floor area is the objects' bounding-circle areas over this")
    ap.add_argument("--bin-width", type=float, default=1.1, help="... and at least this many largest radii")
    ap.add_argument("--substeps", type=int, default=20)
    ap.add_argument("--lift-seconds", type=float, default=4.0, help="how long lifting the bin walls takes")
    ap.add_argument("--bin-frames", type=int, default=150, help="frames before the bin walls slide away")
    ap.add_argument("--rest-speed", type=float, default=0.02, help="at rest below this many mean diameters per second")
    ap.add_argument("--rest-angular", type=float, default=0.05, help="... and this many radians per second")
    ap.add_argument("--linear-damping", type=float, default=0.5)
    ap.add_argument("--angular-damping", type=float, default=0.95)
    ap.add_argument("--out", required=True)
    return ap.parse_args(argv)


def read_obj(path):
    vs, fs = [], []
    with open(path) as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                vs.append(tuple(float(x) for x in p[1:4]))
            elif p[0] == "f":
                idx = [int(x.split("/")[0]) for x in p[1:]]
                idx = [i - 1 if i > 0 else len(vs) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    fs.append((idx[0], idx[k], idx[k + 1]))
    if not vs or not fs:
        raise SystemExit("%s: no vertices or faces" % path)
    return vs, fs


def counts_from_mix(names, count, mix):
    w = {n: 1.0 for n in names}
    if mix:
        w = {n: 0.0 for n in names}
        for part in mix.split(","):
            n, x = part.split(":")
            if n not in w:
                raise SystemExit("--mix: %s is not a template" % n)
            w[n] = float(x)
    total = sum(w.values())
    exact = {n: count * w[n] / total for n in names}
    c = {n: int(math.floor(exact[n] + 1e-9)) for n in names}
    for n in sorted(names, key=lambda n: -(exact[n] - c[n]))[:count - sum(c.values())]:
        c[n] += 1
    return c


def main():
    a = parse_args()
    rng = random.Random(a.seed)
    lo, hi = (float(x) for x in a.scale_range.split(","))
    templates = []
    for t in a.template:
        name, path = t.split("=", 1)
        templates.append((name, os.path.abspath(path), read_obj(path)))
    names = [t[0] for t in templates]
    counts = counts_from_mix(names, a.count, a.mix)
    order = [n for n in names for _ in range(counts[n])]
    rng.shuffle(order)

    # Template centers and diameters (bounding box), and the simulation unit factor k.
    info = {}
    for name, path, (vs, fs) in templates:
        mn = Vector([min(v[i] for v in vs) for i in range(3)])
        mx = Vector([max(v[i] for v in vs) for i in range(3)])
        info[name] = ((mn + mx) / 2, (mx - mn).length)
    mean_d = sum(info[n][1] for n in order) / len(order) * (lo + hi) / 2
    k = 1.0 / mean_d

    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    fps = sc.render.fps
    bpy.ops.rigidbody.world_add()
    rbw = sc.rigidbody_world
    rbw.substeps_per_frame = a.substeps
    rbw.solver_iterations = 20
    rbw.point_cache.frame_start = 1
    rbw.point_cache.frame_end = a.frames
    sc.frame_start, sc.frame_end = 1, a.frames

    meshes = {}
    for name, path, (vs, fs) in templates:
        # The collision shape is the convex hull of the mesh (CONVEX_HULL), so simulate the hull
        # itself: the same shape at a fraction of the vertices. Centered on the bounding-box center:
        # Blender puts the center of mass at the origin.
        c = info[name][0]
        bm = bmesh.new()
        for v in vs:
            bm.verts.new(tuple(k * (v[i] - c[i]) for i in range(3)))
        res = bmesh.ops.convex_hull(bm, input=bm.verts)
        for v in res.get("geom_interior", []) + res.get("geom_unused", []):
            if isinstance(v, bmesh.types.BMVert) and v.is_valid:
                bm.verts.remove(v)
        me = bpy.data.meshes.new(name)
        bm.to_mesh(me)
        bm.free()
        me.update()
        meshes[name] = me

    def add_body(obj, kind, shape, margin):
        sc.collection.objects.link(obj)
        bpy.context.view_layer.objects.active = obj
        for o in sc.objects:
            o.select_set(o is obj)
        bpy.ops.rigidbody.object_add(type=kind)
        obj.rigid_body.collision_shape = shape
        obj.rigid_body.use_margin = True
        obj.rigid_body.collision_margin = margin

    def box_mesh(name, hx, hy, hz):
        m = bpy.data.meshes.new(name)
        v = [(x, y, z) for z in (-hz, hz) for y in (-hy, hy) for x in (-hx, hx)]
        f = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
        m.from_pydata(v, [], f)
        m.update()
        return m

    # Ground: a thick passive box whose top face is z = 0.
    n = len(order)
    side = max(6.0, 3.0 * math.sqrt(n))
    ground = bpy.data.objects.new("ground", box_mesh("ground", side, side, 1.0))
    ground.location.z = -1.0
    add_body(ground, "PASSIVE", "BOX", 0.001)
    ground.rigid_body.friction = 0.9

    # Start poses: each object in its bounding sphere (radius r_i = half its diameter), spheres
    # dropped greedily into a bin (four animated passive walls) a little wider than the largest
    # object: at a random spot, as low as the spheres below allow, so nothing interpenetrates at
    # the start. The objects fall into a tight heap; then the walls slide outward and the heap
    # slumps and settles on its own.
    radius = lambda nm, s_: 0.5 * info[nm][1] * s_ * k
    scales = [rng.uniform(lo, hi) for _ in order]
    rmax = max(radius(nm, s_) for nm, s_ in zip(order, scales))
    half = max(a.bin_width * rmax, math.sqrt(sum(math.pi * radius(nm, s_) ** 2 for nm, s_ in zip(order, scales))
                                                 / a.layers) / 2)
    spheres = []
    for nm, s_ in zip(order, scales):
        r = radius(nm, s_)
        best = None
        for _ in range(8):
            x, y = rng.uniform(-half + r, half - r) if half > r else 0.0, rng.uniform(-half + r, half - r) if half > r else 0.0
            z = r + 0.02
            for (x2, y2, z2, r2) in spheres:
                dxy2 = (x - x2) ** 2 + (y - y2) ** 2
                if dxy2 < (r + r2) ** 2:
                    z = max(z, z2 + math.sqrt((r + r2) ** 2 - dxy2) + 0.02)
            if best is None or z < best[2]:
                best = (x, y, z)
        spheres.append(best + (r,))
    wall_h = max(z + r for x, y, z, r in spheres) + rmax
    cell = 2 * rmax
    t_wall = 0.5 * cell
    walls = []
    for i, (dx, dy) in enumerate([(1, 0), (-1, 0), (0, 1), (0, -1)]):
        hx, hy = (t_wall / 2, half + t_wall) if dx else (half + t_wall, t_wall / 2)
        w = bpy.data.objects.new("wall%d" % i, box_mesh("wall%d" % i, hx, hy, wall_h / 2))
        w.location = Vector((dx * (half + t_wall / 2), dy * (half + t_wall / 2), wall_h / 2))
        add_body(w, "PASSIVE", "BOX", 0.001)
        w.rigid_body.kinematic = True
        w.rigid_body.friction = 0.1
        # still until a.bin_frames, then lifted slowly clear of the heap (like lifting a tube off
        # a heap of sand; sliding the walls outward let the heap spread much wider)
        w.keyframe_insert("location", frame=1)
        w.keyframe_insert("location", frame=a.bin_frames)
        w.location = w.location + Vector((0, 0, wall_h + cell))
        w.keyframe_insert("location", frame=a.bin_frames + int(a.lift_seconds * fps))
        walls.append(w)
    free_frame = a.bin_frames + int(a.lift_seconds * fps)

    objs = []
    for i, name in enumerate(order):
        o = bpy.data.objects.new("%s.%03d" % (name, i), meshes[name])
        x, y, z, _ = spheres[i]
        q = Quaternion((rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1))).normalized()
        o.matrix_world = Matrix.Translation(Vector((x, y, z))) @ q.to_matrix().to_4x4() @ Matrix.Scale(scales[i], 4)
        add_body(o, "ACTIVE", "CONVEX_HULL", 0.005)
        o.rigid_body.friction = 0.9
        o.rigid_body.restitution = 0.0
        # strong angular damping: Blender exposes no rolling friction, and without it a can on
        # its side rolls away from the heap
        o.rigid_body.linear_damping = a.linear_damping
        o.rigid_body.angular_damping = a.angular_damping
        objs.append((name, o))

    # Simulate until every object is at rest (speeds under the thresholds, in simulation units:
    # mean diameters per second and radians per second) for half a second after the walls are
    # gone, or until a.frames.
    def speeds(prev):
        out = []
        for _, o in objs:
            m0, m1 = prev[o.name], o.matrix_world
            lin = (m1.translation - m0.translation).length * fps
            d = m0.to_quaternion().rotation_difference(m1.to_quaternion())
            ang = abs(d.angle if d.angle <= math.pi else 2 * math.pi - d.angle) * fps
            out.append((lin, ang))
        return out

    prev = {o.name: o.matrix_world.copy() for _, o in objs}
    calm, frame, moving = 0, 1, n
    for frame in range(1, a.frames + 1):
        sc.frame_set(frame)
        sp = speeds(prev)
        prev = {o.name: o.matrix_world.copy() for _, o in objs}
        moving = sum(1 for lin, ang in sp if lin > a.rest_speed or ang > a.rest_angular)
        calm = calm + 1 if moving == 0 else 0
        if frame > free_frame and calm >= fps // 2:
            break
        if frame % 100 == 0 or frame == a.bin_frames:
            zs = [o.matrix_world.translation for _, o in objs]
            print("frame %d: %d moving; centers span %.3g x %.3g m, top center %.3g m" % (
                frame, moving, (max(p.x for p in zs) - min(p.x for p in zs)) / k,
                (max(p.y for p in zs) - min(p.y for p in zs)) / k, max(p.z for p in zs) / k))
    frames_run = frame

    # Heap extent (world bounding boxes of the hulls) and the most isolated object (nearest other
    # center, in mean diameters), both in scene units.
    low = []
    mn, mx = [float("inf")] * 3, [-float("inf")] * 3
    for _, o in objs:
        wv = [o.matrix_world @ v.co for v in o.data.vertices]
        low.append(min(p[2] for p in wv))
        for i in range(3):
            mn[i] = min(mn[i], min(p[i] for p in wv))
            mx[i] = max(mx[i], max(p[i] for p in wv))
    # stacked: lowest point more than 5% of a mean diameter above the ground (resting on others)
    stacked = sum(1 for z in low if z > 0.05)
    centers = [o.matrix_world.translation for _, o in objs]
    iso = max(min((c - d).length for d in centers if d is not c) for c in centers) if n > 1 else 0.0
    below = min(low) / k
    settle = {"objects": n, "moving": moving, "frames": frames_run, "fps": fps, "max_frames": a.frames,
              "rest_speed": a.rest_speed / k, "rest_angular": a.rest_angular,
              "bin": [2 * half / k, 2 * half / k], "bin_removed_frame": free_frame, "bin_height": wall_h / k,
              "footprint": [(mx[0] - mn[0]) / k, (mx[1] - mn[1]) / k], "height": mx[2] / k,
              "lowest_z": below, "stacked": stacked, "most_isolated_nn_diameters": iso}

    out_dir = os.path.dirname(os.path.abspath(a.out))
    objects = []
    for name, o in objs:
        m = o.matrix_world.copy()
        # template -> scene = K^-1 M K T(-c): the mesh data is k (v - c), K = diag(k).
        pose = Matrix.Scale(1.0 / k, 4) @ m @ Matrix.Scale(k, 4) @ Matrix.Translation(-info[name][0])
        objects.append({"template": name, "pose": [pose[r][c] for r in range(4) for c in range(4)]})
    scene = {"format": "infermod-scene", "version": 1,
             "source": "blender rigid bodies (%d frames, %d still moving)" % (frames_run, moving),
             "templates": [{"name": nm, "path": os.path.relpath(p, out_dir)} for nm, p, _ in templates],
             "objects": objects, "ground": {"z": 0.0}, "settle": settle}
    with open(a.out, "w") as f:
        json.dump(scene, f, indent=1)
    print("blender pile: %d objects, %d at rest, %d still moving after %d frames (limit %d) -> %s"
          % (n, n - moving, moving, frames_run, a.frames, a.out))
    print("blender pile: " + json.dumps(settle))


main()
