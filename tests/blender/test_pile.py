"""infermod.pile / settle / push and the export with collision nodes, in a real Blender.

Scaled for CI (well under a minute per Blender): 30 objects (28 boxes, a torus, a bent pipe),
dropped in batches. What is checked: everything at rest, nothing below the ground, little
interpenetration (sampled volumes), a box inside a torus hole with convex decomposition where
the torus' convex hull holds it on top, export + re-import (glTF in 4.x; COLLADA in Debian's
3.4, whose glTF importer is broken) and cancel/failure leaving the scene as it was.
"""
import importlib
import math
import re
import os

import bpy
import numpy as np
import pytest
from mathutils import Matrix, Vector
from mathutils.bvhtree import BVHTree


# --- meshes (built here, so the test does not depend on primitive operators) ------------------

def _object(name, verts, faces):
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(map(float, v)) for v in verts], [], [tuple(f) for f in faces])
    me.update()
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def make_box(name, size, location=(0, 0, 0)):
    sx, sy, sz = (np.asarray(size, float) / 2) if np.ndim(size) else (size / 2,) * 3
    v = [(x * sx, y * sy, z * sz) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    f = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    ob = _object(name, v, f)
    ob.location = location
    return ob


def _tube(path_points, ring_radius, tube_radius, segments):
    """Quads of a closed tube swept along a closed polyline (for the torus)."""
    n = len(path_points)
    verts, faces = [], []
    for i, (c, u, w) in enumerate(path_points):
        for j in range(segments):
            a = 2 * math.pi * j / segments
            verts.append(tuple(np.asarray(c) + tube_radius * (math.cos(a) * np.asarray(u) + math.sin(a) * np.asarray(w))))
    for i in range(n):
        for j in range(segments):
            i2, j2 = (i + 1) % n, (j + 1) % segments
            faces.append((i * segments + j, i2 * segments + j, i2 * segments + j2, i * segments + j2))
    return verts, faces


def make_torus(name, major=0.6, minor=0.15, location=(0, 0, 0), n=24, m=10):
    pts = []
    for i in range(n):
        t = 2 * math.pi * i / n
        radial = (math.cos(t), math.sin(t), 0.0)
        pts.append(((major * radial[0], major * radial[1], 0.0), radial, (0.0, 0.0, 1.0)))
    v, f = _tube(pts, major, minor, m)
    ob = _object(name, v, f)
    ob.location = location
    return ob


def make_bent_pipe(name, bend_radius=0.4, radius=0.1, location=(0, 0, 0), n=10, m=12):
    """A solid pipe bent by 90 degrees (a quarter of a torus with flat end caps)."""
    verts, faces = [], []
    for i in range(n + 1):
        t = 0.5 * math.pi * i / n
        c = np.array([bend_radius * math.cos(t), bend_radius * math.sin(t), 0.0])
        u = np.array([math.cos(t), math.sin(t), 0.0])
        for j in range(m):
            a = 2 * math.pi * j / m
            verts.append(tuple(c + radius * (math.cos(a) * u + math.sin(a) * np.array([0, 0, 1.0]))))
    for i in range(n):
        for j in range(m):
            j2 = (j + 1) % m
            faces.append((i * m + j, (i + 1) * m + j, (i + 1) * m + j2, i * m + j2))
    faces.append(tuple(range(m)))
    faces.append(tuple(n * m + j for j in reversed(range(m))))
    ob = _object(name, verts, faces)
    ob.location = location
    return ob


# --- measurements ------------------------------------------------------------------------

def world_bvh(ob):
    me = ob.data
    mw = ob.matrix_world
    verts = [mw @ v.co for v in me.vertices]
    return BVHTree.FromPolygons(verts, [tuple(p.vertices) for p in me.polygons])


def inside(bvh, p):
    """Ray parity along +x and +z (both must agree: robust against grazing hits)."""
    votes = 0
    for d in (Vector((1, 0.0123, 0.0071)), Vector((0.0093, 0.0137, 1))):
        d.normalize()
        count, o = 0, Vector(p)
        for _ in range(64):
            hit, _, _, dist = bvh.ray_cast(o, d)
            if hit is None:
                break
            count += 1
            o = hit + d * 1e-5
        votes += count % 2
    return votes == 2


def interior_samples(ob, bvh, count, rng):
    c = np.array([ob.matrix_world @ Vector(b) for b in ob.bound_box])
    lo, hi = c.min(0), c.max(0)
    out = []
    for _ in range(40):
        for p in rng.uniform(lo, hi, size=(count, 3)):
            if inside(bvh, p):
                out.append(p)
                if len(out) == count:
                    return np.array(out)
    return np.array(out)


def world_min_z(ob):
    mw = ob.matrix_world
    return min((mw @ v.co).z for v in ob.data.vertices)


def heap_objects():
    objs = []
    rng = np.random.default_rng(3)
    for i in range(28):
        objs.append(make_box("PileBox%02d" % i, rng.uniform(0.15, 0.35, size=3), (0, 0, 5 + i)))
    torus = make_torus("PileTorus", location=(0, 0, 40))
    pipe = make_bent_pipe("PilePipe", location=(0, 0, 45))
    objs = objs[:7] + [torus] + objs[7:19] + [pipe] + objs[19:]  # concave ones mid-heap
    return objs, torus, pipe


@pytest.fixture
def pile_modules(addon):
    """The add-on's pile modules, with every object that was in the scene before the test
    hidden (visible meshes are passive colliders: the factory scene's Cube would be one)."""
    vl = bpy.context.view_layer
    hidden = [o.name for o in vl.objects if o is not None and not o.hide_get()]
    for name in hidden:
        vl.objects[name].hide_set(True)
    yield _pile_modules(addon)
    vl = bpy.context.view_layer  # a test may have loaded a new file
    for name in hidden:
        ob = vl.objects.get(name)
        if ob is not None:
            ob.hide_set(False)


def _pile_modules(addon):
    return (importlib.import_module(addon[0] + ".blender.pile.sim"),
            importlib.import_module(addon[0] + ".blender.pile.decompose"),
            importlib.import_module(addon[0] + ".blender.operators.pile"))


def run_op(op, objects, **kw):
    coll = bpy.data.collections.new("infermod_test_targets")
    for o in objects:
        coll.objects.link(o)
    try:
        return op(collection=coll.name, **kw)
    finally:
        bpy.data.collections.remove(coll)


# --- tests -------------------------------------------------------------------------------

def test_heap_of_30_at_rest_above_ground_little_interpenetration(addon, clean_scene, pile_modules):
    sim, decompose, ops = pile_modules
    objs, torus, pipe = heap_objects()
    shape = 'DECOMPOSE' if decompose.available() else 'CONVEX_HULL'
    torus["infermod_shape"] = shape
    pipe["infermod_shape"] = shape
    r = run_op(bpy.ops.infermod.pile, objs, batch_size=6, frame_limit=150, rest_speed=0.05, seed=1)
    assert r == {'FINISHED'}
    res = ops.last_result
    assert res.batches == 5
    assert res.at_rest, "not at rest after %d frames (max speed %.3f m/s)" % (res.frames, res.max_speed)
    assert bpy.context.scene.rigidbody_world is None
    assert all(o.rigid_body is None for o in objs)
    assert "infermod_ground" not in bpy.data.objects
    for o in objs:
        # Nothing below the ground (z = 0) beyond solver tolerance: 3 mm for boxes; CoACD's pieces
        # only approximate the torus and pipe, so their render meshes get 1 cm. (With Blender's
        # default 4 cm collision margin boxes showed 2.4 cm below the ground: see sim.set_collision_margin.)
        limit = -0.01 if o in (torus, pipe) else -0.003
        assert world_min_z(o) > limit, "%s below the ground: %.3f" % (o.name, world_min_z(o))
        assert o["infermod_mass"] > 0
    if shape == 'DECOMPOSE':
        assert set(res.decomposed) >= {"PileTorus", "PilePipe"}
        assert len(sim.pieces_of(torus)) >= 4
    # the heap is a heap: most objects rest on others, not all spread on the ground
    tops = sorted(max((o.matrix_world @ v.co).z for v in o.data.vertices) for o in objs)
    assert tops[-1] > 0.5
    # interpenetration: share of each object's sampled interior inside another object
    rng = np.random.default_rng(0)
    bvhs = {o: world_bvh(o) for o in objs}
    samples = {o: interior_samples(o, bvhs[o], 150, rng) for o in objs}
    vols = {o: sim.world_volume(o) for o in objs}
    worst = 0.0
    for a in objs:
        ca, ha = np.array([a.matrix_world @ Vector(b) for b in a.bound_box]), None
        for b in objs:
            if a is b:
                continue
            cb = np.array([b.matrix_world @ Vector(x) for x in b.bound_box])
            if np.any(ca.min(0) > cb.max(0)) or np.any(cb.min(0) > ca.max(0)):
                continue
            s = samples[a]
            frac = np.mean([inside(bvhs[b], p) for p in s]) if len(s) else 0.0
            overlap = frac * vols[a]
            worst = max(worst, overlap / min(vols[a], vols[b]))
    assert worst < 0.02, "interpenetration %.1f%% of the smaller object's volume" % (100 * worst)


def test_box_rests_inside_torus_hole_only_with_decomposition(addon, clean_scene, pile_modules):
    sim, decompose, ops = pile_modules
    if not decompose.available():
        pytest.skip("CoACD does not import in this Blender: %s" % decompose.unavailable_reason())
    heights = {}
    for shape in ('CONVEX_HULL', 'DECOMPOSE'):
        torus = make_torus("HoleTorus_" + shape, major=0.6, minor=0.15)
        box = make_box("HoleBox_" + shape, 0.4)
        r = run_op(bpy.ops.infermod.pile, [torus, box], shape=shape, batch_size=1,
                   random_rotation=False, jitter=0.0, frame_limit=200)
        assert r == {'FINISHED'}
        heights[shape] = box.matrix_world.translation.z
        for o in (torus, box):
            o.hide_set(True)  # out of the next run's passive colliders
    # hull: the box lies on the hull's flat top (z = 0.3 + 0.2); decomposed: in the hole on the ground
    assert heights['CONVEX_HULL'] > 0.4, heights
    assert heights['DECOMPOSE'] < 0.25, heights


def test_export_reimport_same_objects_and_transforms(addon, pile_modules, tmp_path):
    sim, decompose, ops = pile_modules
    from importlib import import_module
    export = import_module(addon[0] + ".blender.pile.export")
    bpy.ops.wm.read_homefile(use_empty=True)
    objs = [make_box("ExBox%d" % i, 0.3) for i in range(3)] + [make_torus("ExTorus")]
    if decompose.available():
        objs[-1]["infermod_shape"] = 'DECOMPOSE'
    assert run_op(bpy.ops.infermod.pile, objs, batch_size=0, frame_limit=120) == {'FINISHED'}
    if bpy.app.version >= (4, 0, 0):
        path = str(tmp_path / "heap.glb")
    else:  # Debian 3.4's glTF importer fails on numpy 1.24 (np.bool); COLLADA round-trips
        path = str(tmp_path / "heap.dae")
    assert bpy.ops.infermod.export_physics(filepath=path) == {'FINISHED'}
    expected = {o.name: o.matrix_world.copy() for o in bpy.context.scene.objects if o.type == 'MESH'}
    for i in range(3):  # a CONVEX_HULL object gets one hull node, made for the export only
        assert "UCX_ExBox%d_00" % i not in expected
        expected["UCX_ExBox%d_00" % i] = bpy.data.objects["ExBox%d" % i].matrix_world.copy()
    if decompose.available():
        assert sum(n.startswith("UCX_ExTorus_") for n in expected) >= 4
    bpy.ops.wm.read_homefile(use_empty=True)
    if path.endswith(".glb"):
        assert bpy.ops.import_scene.gltf(filepath=path) == {'FINISHED'}
    else:
        assert bpy.ops.wm.collada_import(filepath=path) == {'FINISHED'}
    got = {o.name: o.matrix_world.copy() for o in bpy.context.scene.objects if o.type == 'MESH'}
    assert sorted(got) == sorted(expected)
    for name, m in expected.items():
        d = np.abs(np.array(got[name]) - np.array(m)).max()
        assert d < 1e-4, "%s moved by %.2e on the round trip" % (name, d)
    if path.endswith(".glb"):
        assert got and bpy.data.objects["ExBox0"].get("infermod_mass", 0) > 0  # extras came back
    bpy.ops.wm.read_homefile(use_empty=True)


def snapshot_state():
    sc = bpy.context.scene
    return (sorted(o.name for o in bpy.data.objects), len(bpy.data.meshes),
            {o.name: np.array(o.matrix_world) for o in sc.objects}, sc.rigidbody_world, sc.frame_current)


def assert_same_state(before, after):
    assert before[0] == after[0]
    assert before[1] == after[1]
    assert before[3] is None and after[3] is None
    assert before[4] == after[4]
    for name, m in before[2].items():
        assert np.abs(after[2][name] - m).max() < 1e-6, name


def test_cancel_mid_run_leaves_scene_unchanged(addon, clean_scene, pile_modules):
    sim, decompose, ops = pile_modules
    objs = [make_box("CancelBox%d" % i, 0.3, (i, 0, 2)) for i in range(4)] + [make_torus("CancelTorus")]
    objs[-1]["infermod_shape"] = 'DECOMPOSE'
    objs[0].rotation_mode = 'QUATERNION'
    bpy.context.scene.frame_set(7)
    before = snapshot_state()
    job = sim.Job(bpy.context, objs, sim.Settings(frame_limit=100), mode='PILE', batch_size=2)
    steps = job.steps()
    for _ in range(30):  # mid-simulation (the second batch), what Esc interrupts in the UI
        next(steps)
    assert bpy.context.scene.rigidbody_world is not None
    steps.close()
    job.cancel()
    assert_same_state(before, snapshot_state())
    assert "infermod_mass" not in objs[0]
    assert objs[0].rotation_mode == 'QUATERNION'


def test_failure_leaves_scene_unchanged(addon, clean_scene, pile_modules):
    objs = [make_box("FailBox%d" % i, 0.3, (i, 0, 1)) for i in range(2)]
    before = snapshot_state()
    # an existing rigid body world: refused with a message, nothing touched
    bpy.ops.rigidbody.world_add()
    try:
        with pytest.raises(RuntimeError, match="already has a rigid body world"):
            run_op(bpy.ops.infermod.pile, objs)
    finally:
        bpy.ops.rigidbody.world_remove()
    # nothing to pile
    with pytest.raises(RuntimeError, match="select mesh objects"):
        run_op(bpy.ops.infermod.pile, [])
    # a failure deep in the run (a mesh CoACD cannot take: one triangle) restores the scene
    flat = _object("FailFlat", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)])
    flat["infermod_shape"] = 'DECOMPOSE'
    before = snapshot_state()
    sim, decompose, ops = pile_modules
    if decompose.available():
        with pytest.raises(RuntimeError, match="failed, scene unchanged"):
            run_op(bpy.ops.infermod.pile, objs + [flat])
    assert_same_state(before, snapshot_state())


def test_push_moves_heap_up_and_it_settles(addon, clean_scene, pile_modules):
    sim, decompose, ops = pile_modules
    objs = [make_box("PushBox%d" % i, 0.3) for i in range(6)]
    assert run_op(bpy.ops.infermod.pile, objs, batch_size=0, frame_limit=120, seed=2) == {'FINISHED'}
    before = {o.name: o.matrix_world.translation.copy() for o in objs}
    x, y = objs[0].matrix_world.translation.xy  # push up from under the first box
    r = run_op(bpy.ops.infermod.push, objs, point=(x, y, -0.3), direction=(0, 0, 1), distance=0.6,
               size=0.5, push_frames=8, frame_limit=200)
    assert r == {'FINISHED'}
    moved = max((o.matrix_world.translation - before[o.name]).length for o in objs)
    assert moved > 0.05, moved
    assert ops.last_result.frames > 16 and ops.last_result.at_rest
    assert all(world_min_z(o) > -0.003 for o in objs)
    assert "infermod_push" not in bpy.data.objects and bpy.context.scene.rigidbody_world is None


def test_settle_separates_overlapping_boxes_a_little(addon, clean_scene, pile_modules):
    a = make_box("SettleA", 0.4, (0, 0, 1))
    b = make_box("SettleB", 0.4, (0.3, 0, 1))  # 0.1 overlap along x
    r = run_op(bpy.ops.infermod.settle, [a, b], frame_limit=60)
    assert r == {'FINISHED'}
    gap = (b.matrix_world.translation - a.matrix_world.translation).length
    assert gap > 0.38, gap  # pushed apart to (nearly) touching
    assert gap < 0.45, gap  # and no further
    assert abs(a.matrix_world.translation.z - 1) < 0.1  # no gravity in a settle


def test_decomposition_falls_back_to_hull_without_coacd(addon, clean_scene, pile_modules, monkeypatch):
    sim, decompose, ops = pile_modules
    monkeypatch.setattr(decompose, "_coacd", None)
    monkeypatch.setattr(decompose, "_reason", "CoACD hidden by the test")
    torus = make_torus("FallbackTorus")
    assert run_op(bpy.ops.infermod.pile, [torus], shape='DECOMPOSE', frame_limit=60) == {'FINISHED'}
    assert ops.last_result.fell_back == ["FallbackTorus"]
    assert sim.pieces_of(torus) == []
    assert torus["infermod_collision"] == 'CONVEX_HULL'


def test_export_formats_of_this_build(addon, clean_scene, pile_modules, tmp_path):
    from importlib import import_module
    export = import_module(addon[0] + ".blender.pile.export")
    box = make_box("FmtBox", 0.3, (0, 0, 0.15))
    fmts = export.formats()
    assert "GLB" in fmts
    assert ("DAE" in fmts) == bool(bpy.app.build_options.collada)
    assert ("USD" in fmts) == bool(bpy.app.build_options.usd)
    for fmt, ext in (("GLB", ".glb"), ("DAE", ".dae"), ("USD", ".usdc")):
        path = str(tmp_path / ("f" + ext))
        if fmt in fmts:
            assert bpy.ops.infermod.export_physics(filepath=path) == {'FINISHED'}
            assert os.path.getsize(path) > 0
        else:
            with pytest.raises(RuntimeError, match="no .* exporter"):
                bpy.ops.infermod.export_physics(filepath=path)
    assert "UCX_FmtBox_00" not in bpy.data.objects  # the export's hull is gone again


def test_mesh_shape_objects_pile_and_stay_above_ground(addon, clean_scene, pile_modules):
    objs = [make_box("MeshBox%d" % i, 0.3) for i in range(3)] + [make_torus("MeshTorus")]
    assert run_op(bpy.ops.infermod.pile, objs, shape='MESH', batch_size=0, frame_limit=150) == {'FINISHED'}
    for o in objs:
        assert o["infermod_collision"] == 'MESH'
        assert world_min_z(o) > -0.05, (o.name, world_min_z(o))


def test_one_box_piles_and_exports_in_plain_words(addon, clean_scene, pile_modules, tmp_path, capfd):
    """The reports say "1 object" and "at rest"; an object named with a space and a dot exports
    its hull as UCX_<name with _>_00."""
    box = make_box("block generated.7", 0.3, (0, 0, 1))
    capfd.readouterr()
    assert run_op(bpy.ops.infermod.pile, [box], frame_limit=120) == {'FINISHED'}
    assert "Pile: 1 object at rest after" in capfd.readouterr().out  # printed: no window
    assert not any(o.name.startswith("infermod_ground") for o in bpy.data.objects)
    ext = ".glb" if bpy.app.version >= (4, 0, 0) else ".dae"  # 3.4's glTF export works, COLLADA is quicker
    path = str(tmp_path / ("named" + ext))
    assert bpy.ops.infermod.export_physics(filepath=path, selected_only=False) == {'FINISHED'}
    data = open(path, "rb").read()
    if ext == ".glb":
        import json
        import struct
        length = struct.unpack_from("<I", data, 12)[0]
        names = [n.get("name", "") for n in json.loads(data[20:20 + length])["nodes"]]
    else:
        names = re.findall(r'<node id="[^"]*" name="([^"]*)"', data.decode("utf-8"))
    assert "UCX_block_generated_7_00" in names, names
    assert not any(n.startswith("UCX_") and " " in n for n in names), names
