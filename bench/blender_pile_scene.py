"""A physically settled pile for the benchmark harness: drops template instances with Blender's
rigid bodies (CONVEX_HULL shapes) onto a ground plane at z = 0 and writes the same SCENE.json as
`infermod pile` (docs/formats.md), with each pose the object's final matrix_world including the
template-to-object scale.

    blender -b --factory-startup --python-exit-code 1 --python bench/blender_pile_scene.py -- \
        --template box=box.obj --template can=can.obj --count 20 [--mix box:1,can:3] \
        [--scale-range 0.9,1.1] [--seed 1] [--frames 200] --out SCENE.json

Templates are read from .obj files by this script (v and f records), so no importer changes the
axes. Small objects are simulated in units scaled so that the mean diameter is about 1 (Bullet
behaves best there) and the poses are scaled back. Objects start on a jittered 3-D grid above the
heap footprint with random rotations (seeded).
"""
import argparse
import json
import math
import os
import random
import sys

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
    ap.add_argument("--frames", type=int, default=200)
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

    # Template centres and diameters (bounding box), and the simulation unit factor k.
    info = {}
    for name, path, (vs, fs) in templates:
        mn = Vector([min(v[i] for v in vs) for i in range(3)])
        mx = Vector([max(v[i] for v in vs) for i in range(3)])
        info[name] = ((mn + mx) / 2, (mx - mn).length)
    mean_d = sum(info[n][1] for n in order) / len(order) * (lo + hi) / 2
    k = 1.0 / mean_d

    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    bpy.ops.rigidbody.world_add()
    rbw = sc.rigidbody_world
    rbw.substeps_per_frame = 10
    rbw.solver_iterations = 10
    rbw.point_cache.frame_start = 1
    rbw.point_cache.frame_end = a.frames
    sc.frame_start, sc.frame_end = 1, a.frames

    meshes = {}
    for name, path, (vs, fs) in templates:
        me = bpy.data.meshes.new(name)
        # Centred on the bounding-box centre: Blender puts the centre of mass at the origin.
        c = info[name][0]
        me.from_pydata([tuple(k * (v[i] - c[i]) for i in range(3)) for v in vs], [], fs)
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

    # Ground: a thick passive box whose top face is z = 0.
    n = len(order)
    side = max(4.0, 2.5 * math.sqrt(n))
    g = bpy.data.meshes.new("ground")
    s, d = side, 2.0
    # centred on its origin (a BOX shape is centred there), top face at z = 0
    gv = [(x, y, z) for z in (-d / 2, d / 2) for y in (-s, s) for x in (-s, s)]
    gf = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    g.from_pydata(gv, [], gf)
    ground = bpy.data.objects.new("ground", g)
    ground.location.z = -d / 2
    add_body(ground, "PASSIVE", "BOX", 0.001)

    # Start poses on a jittered grid above the footprint, one cell per object.
    per_layer = max(1, int(math.ceil(math.sqrt(n / 3.0))) ** 2)
    row = int(round(math.sqrt(per_layer)))
    # One cell holds the largest object in any orientation (simulation units).
    cell = 1.05 * max(info[nm][1] for nm in order) * hi * k
    objs = []
    for i, name in enumerate(order):
        o = bpy.data.objects.new("%s.%03d" % (name, i), meshes[name])
        layer, j = divmod(i, per_layer)
        x = (j % row - (row - 1) / 2) * cell + rng.uniform(-0.15, 0.15) * cell
        y = (j // row - (row - 1) / 2) * cell + rng.uniform(-0.15, 0.15) * cell
        z = 0.7 * cell + layer * cell
        q = Quaternion((rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1))).normalized()
        sc_ = rng.uniform(lo, hi)
        o.matrix_world = Matrix.Translation(Vector((x, y, z))) @ q.to_matrix().to_4x4() @ Matrix.Scale(sc_, 4)
        add_body(o, "ACTIVE", "CONVEX_HULL", 0.005)
        o.rigid_body.friction = 0.9
        o.rigid_body.linear_damping = 0.2
        o.rigid_body.angular_damping = 0.4
        objs.append((name, o))

    last = {}
    for f in range(1, a.frames + 1):
        sc.frame_set(f)
        if f == a.frames - 10:
            last = {o.name: o.matrix_world.translation.copy() for _, o in objs}
    moving = sum(1 for _, o in objs if (o.matrix_world.translation - last[o.name]).length > 0.01)

    out_dir = os.path.dirname(os.path.abspath(a.out))
    objects = []
    for name, o in objs:
        m = o.matrix_world.copy()
        # template -> scene = K^-1 M K T(-c): the mesh data is k (v - c), K = diag(k).
        pose = Matrix.Scale(1.0 / k, 4) @ m @ Matrix.Scale(k, 4) @ Matrix.Translation(-info[name][0])
        objects.append({"template": name, "pose": [pose[r][c] for r in range(4) for c in range(4)]})
    scene = {"format": "infermod-scene", "version": 1, "source": "blender rigid bodies (%d frames)" % a.frames,
             "templates": [{"name": nm, "path": os.path.relpath(p, out_dir)} for nm, p, _ in templates],
             "objects": objects, "ground": {"z": 0.0}}
    with open(a.out, "w") as f:
        json.dump(scene, f, indent=1)
    print("blender pile: %d objects, %d still moving after %d frames -> %s" % (len(objs), moving, a.frames, a.out))


main()
