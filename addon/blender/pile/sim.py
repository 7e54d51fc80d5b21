"""The Blender side of pile/settle/push: rigid-body set-up, stepping, snapshot and restore.

Facts this relies on (shared/reference/blender_notes.md §4, checked in 3.4 and 4.5):
- the simulation must be stepped frame by frame from the cache's frame_start;
- a COMPOUND parent's own mesh does not collide, only its children do, so a decomposed object
  is a COMPOUND parent with one ACTIVE CONVEX_HULL child per convex piece;
- bake_to_keyframes needs a UI area, so the pose is recorded per frame from matrix_world and
  applied after ``rigidbody.world_remove`` (which also drops every object's rigid body);
- linking an object into the world's collection gives it a rigid body (ACTIVE) without the
  rigidbody.objects_add operator, and unlinking it takes it out of the simulation (its settings
  stay); a change of the collection resets the cache, so the next run from frame 1 starts at
  the objects' current poses. In the window every operator call is a line in the Info log, so
  a run calls only two (world_add and world_remove), however many batches it has.

A run is a :class:`Job`: ``steps()`` is a generator (one simulated frame per ``next``) that
execute() drains synchronously and modal() advances per timer tick; ``cancel()`` restores the
snapshot taken before anything was touched.
"""
from __future__ import annotations

import time
from typing import Dict, List, Optional

import bmesh
import bpy
import numpy as np
from mathutils import Matrix, Vector

from ..mesh_data import mesh_triangles, new_mesh
from . import decompose, logic

#: Custom properties written on piled objects (the glTF exporter writes them as node extras).
PROP_SHAPE = "infermod_collision"      # CONVEX_HULL | MESH | DECOMPOSE (what was used)
PROP_MASS = "infermod_mass"            # kg
PROP_FRICTION = "infermod_friction"
PROP_RESTITUTION = "infermod_restitution"
PROP_DENSITY = "infermod_density"      # kg/m^3
PROP_PIECE = "infermod_collision_piece"  # on a piece: the render object's name

SHAPES = (('CONVEX_HULL', "Convex Hull", "One convex hull per object (fast)"),
          ('MESH', "Mesh", "The exact triangle mesh (slow, thin walls may tunnel)"),
          ('DECOMPOSE', "Convex Decomposition",
           "Approximate convex decomposition by CoACD as a compound body (concave objects)"))


class PileError(RuntimeError):
    """A user-facing reason the run cannot start."""


# --- geometry helpers ------------------------------------------------------------------------

def world_volume(ob) -> float:
    """Volume of the mesh in world units^3 (object scale applied), from bmesh."""
    bm = bmesh.new()
    try:
        bm.from_mesh(ob.data)
        m = ob.matrix_world.to_3x3().to_4x4()
        bm.transform(m)
        return abs(bm.calc_volume(signed=True))
    finally:
        bm.free()


def world_bbox(ob):
    """(min (3,), max (3,)) of the object's world bounding box corners."""
    c = np.array([ob.matrix_world @ Vector(b) for b in ob.bound_box])
    return c.min(axis=0), c.max(axis=0)


def pieces_of(ob) -> List:
    return [c for c in ob.children if c.get(PROP_PIECE) == ob.name]


# --- snapshot / restore ----------------------------------------------------------------------

class Snapshot:
    """Everything a run may change, so cancel/failure can put it back exactly."""

    def __init__(self, scene):
        self.scene = scene
        self.frame = scene.frame_current
        self.objects = set(bpy.data.objects)
        self.meshes = set(bpy.data.meshes)
        self.matrices = {ob.name: ob.matrix_world.copy() for ob in scene.objects}
        self.rotation_modes = {ob.name: ob.rotation_mode for ob in scene.objects}
        self.props = {ob.name: {k: ob.get(k) for k in (PROP_SHAPE, PROP_MASS, PROP_FRICTION,
                                                        PROP_RESTITUTION, PROP_DENSITY)}
                      for ob in scene.objects}

    def restore(self):
        sc = self.scene
        if sc.rigidbody_world is not None:
            remove_world(sc)
        for ob in [o for o in bpy.data.objects if o not in self.objects]:
            bpy.data.objects.remove(ob)
        for me in [m for m in bpy.data.meshes if m not in self.meshes and m.users == 0]:
            bpy.data.meshes.remove(me)
        for name, m in sorted(self.matrices.items(), key=lambda kv: depth(sc.objects.get(kv[0]))):
            ob = sc.objects.get(name)
            if ob is not None:
                ob.rotation_mode = self.rotation_modes[name]
                ob.matrix_world = m
        for name, props in self.props.items():
            ob = sc.objects.get(name)
            if ob is None:
                continue
            for k, v in props.items():
                if v is None:
                    if k in ob:
                        del ob[k]
                else:
                    ob[k] = v
        sc.frame_set(self.frame)


def depth(ob) -> int:
    d = 0
    while ob is not None and ob.parent is not None:
        ob, d = ob.parent, d + 1
    return d


#: The collection of the rigid-body world a run makes (not linked to the scene).
BODIES_COLLECTION = "infermod rigid bodies"


def remove_world(scene):
    """Removes the run's rigid-body world and with it every rigid body in its collection; then
    the collection itself."""
    rbw = scene.rigidbody_world
    coll = rbw.collection if rbw is not None else None
    if coll is not None:  # bodies taken out between batches keep their settings: drop them too
        for ob in scene.objects:
            if ob.rigid_body is not None and ob.name not in coll.objects:
                coll.objects.link(ob)
    with bpy.context.temp_override(scene=scene):
        bpy.ops.rigidbody.world_remove()
    if coll is not None and coll.name == BODIES_COLLECTION and coll.users == 0:
        bpy.data.collections.remove(coll)


def clear_bodies(scene):
    """Takes every object out of the simulation (between batches; the world stays)."""
    coll = scene.rigidbody_world.collection
    for ob in list(coll.objects):
        coll.objects.unlink(ob)


# --- set-up ----------------------------------------------------------------------------------

class Settings:
    """The options pile/settle/push share (mirrors the operators' properties)."""

    def __init__(self, **kw):
        self.shape = kw.get("shape", 'CONVEX_HULL')
        self.density = kw.get("density", 500.0)          # kg/m^3
        self.friction = kw.get("friction", 0.5)
        self.restitution = kw.get("restitution", 0.0)    # bounciness
        self.threshold = kw.get("decompose_threshold", 0.05)
        self.max_pieces = kw.get("max_pieces", 12)
        self.rest_speed = kw.get("rest_speed", 0.05)     # m/s
        self.rest_frames = kw.get("rest_frames", 10)
        self.frame_limit = kw.get("frame_limit", 250)     # per batch
        # 10 substeps (Blender's default) let the bottom boxes of a 30-object heap sink ~2.7 cm
        # into the ground; 20 keep them on it
        self.substeps = kw.get("substeps", 20)
        self.iterations = kw.get("iterations", 10)
        self.seed = kw.get("seed", 0)
        # Bullet has no rolling friction in Blender: a curved object (a bent pipe) rocks for
        # ever on a flat floor unless its spin is damped. Sleeping (deactivation) below the
        # rest speed lets a settled heap stay still.
        self.linear_damping = kw.get("linear_damping", 0.1)
        self.angular_damping = kw.get("angular_damping", 0.6)


def set_collision_margin(ob):
    """A collision margin of 1% of the object's size (1 mm to 4 cm) instead of Blender's 4 cm.

    Bullet rounds every convex shape by its margin (Blender embeds it by shrinking the hull), so
    with 4 cm a 20 cm box resting on an edge or corner shows its mesh 1.7 or 2.9 cm below the
    ground it touches. A margin proportional to the size keeps that below a millimeter or two."""
    rb = ob.rigid_body
    rb.use_margin = True
    rb.collision_margin = min(max(0.01 * max(ob.dimensions), 0.001), 0.04)


def add_rigid_bodies(scene, objects, kind):
    """Rigid bodies of type ``kind`` on ``objects``: linked into the world's collection (no
    operator, so no Info-log line and the user's selection untouched)."""
    coll = scene.rigidbody_world.collection
    for ob in objects:
        if ob.name not in coll.objects:
            coll.objects.link(ob)
        ob.rigid_body.type = kind


def ensure_pieces(ob, st: Settings, warnings: List[str]) -> Optional[List]:
    """The convex pieces of ``ob`` as child objects (made once, reused by later runs), or None
    when CoACD is unavailable (the caller falls back to CONVEX_HULL)."""
    existing = pieces_of(ob)
    if existing:
        return existing
    if not decompose.available():
        warnings.append("%s: convex hull instead of decomposition (%s)"
                        % (ob.name, decompose.unavailable_reason()))
        return None
    v, t = mesh_triangles(ob.data)
    parts = decompose.decompose(v, t, st.threshold, st.max_pieces, st.seed)
    out = []
    for i, (pv, pt) in enumerate(parts):
        name = logic.collision_piece_name(ob.name, i)
        piece = bpy.data.objects.new(name, new_mesh(name, pv, pt))
        for coll in ob.users_collection:
            coll.objects.link(piece)
        piece.parent = ob
        piece.matrix_parent_inverse = Matrix.Identity(4)  # piece vertices are in ob's local frame
        piece.display_type = 'WIRE'
        piece.hide_render = True
        piece[PROP_PIECE] = ob.name
        out.append(piece)
    # the pieces' world matrices must be current before the simulation reads them at frame 1
    bpy.context.view_layer.update()
    return out


def setup_world(scene, st: Settings, gravity=True):
    if scene.rigidbody_world is None:
        with bpy.context.temp_override(scene=scene):
            bpy.ops.rigidbody.world_add()
    rbw = scene.rigidbody_world
    if rbw.collection is None:
        rbw.collection = bpy.data.collections.new(BODIES_COLLECTION)
    rbw.substeps_per_frame = st.substeps
    rbw.solver_iterations = st.iterations
    rbw.point_cache.frame_start = 1
    rbw.point_cache.frame_end = st.frame_limit + 1
    rbw.effector_weights.gravity = 1.0 if gravity else 0.0
    return rbw


def make_bodies(scene, actives, passives, st: Settings, result: logic.PileResult, warnings,
                damping=None):
    """Rigid bodies: ``actives`` with the chosen shape, mass = volume x density; passives MESH."""
    add_rigid_bodies(scene, passives, 'PASSIVE')
    passive_pieces = [p for ob in passives for p in pieces_of(ob)]
    add_rigid_bodies(scene, passive_pieces, 'PASSIVE')
    for ob in passives:
        ob.rigid_body.collision_shape = passive_shape(ob)
        ob.rigid_body.friction = st.friction
    for p in passive_pieces:
        p.rigid_body.collision_shape = 'CONVEX_HULL'
        p.rigid_body.friction = st.friction
    shapes = {}
    for ob in actives:
        shape = ob.get("infermod_shape", st.shape)  # a per-object override
        pieces = ensure_pieces(ob, st, warnings) if shape == 'DECOMPOSE' else None
        if shape == 'DECOMPOSE' and pieces is None:
            shape = 'CONVEX_HULL'
            if ob.name not in result.fell_back:
                result.fell_back.append(ob.name)
        elif shape == 'DECOMPOSE' and ob.name not in result.decomposed:
            result.decomposed.append(ob.name)
        shapes[ob] = (shape, pieces)
    add_rigid_bodies(scene, actives, 'ACTIVE')
    all_pieces = [p for s, ps in shapes.values() if ps for p in ps]
    add_rigid_bodies(scene, all_pieces, 'ACTIVE')
    for ob, (shape, pieces) in shapes.items():
        rb = ob.rigid_body
        mass = max(world_volume(ob) * st.density, 1e-3)
        rb.collision_shape = 'COMPOUND' if pieces else shape
        set_collision_margin(ob)
        rb.mass = mass
        rb.friction = st.friction
        rb.restitution = st.restitution
        rb.linear_damping = st.linear_damping if damping is None else damping
        rb.angular_damping = st.angular_damping if damping is None else damping
        rb.use_deactivation = damping is None
        rb.deactivate_linear_velocity = max(st.rest_speed, 1e-3)
        rb.deactivate_angular_velocity = max(st.rest_speed, 1e-3) / max(0.5 * max(ob.dimensions), 1e-3)
        for p in pieces or ():
            p.rigid_body.collision_shape = 'CONVEX_HULL'
            set_collision_margin(p)
            p.rigid_body.friction = st.friction
            p.rigid_body.restitution = st.restitution
            p.rigid_body.mass = mass / len(pieces)
        ob[PROP_SHAPE] = 'DECOMPOSE' if pieces else shape
        ob[PROP_MASS] = mass
        ob[PROP_FRICTION] = st.friction
        ob[PROP_RESTITUTION] = st.restitution
        ob[PROP_DENSITY] = st.density


def passive_shape(ob) -> str:
    """Collision shape of a passive collider (the ground, the existing heap, the user's props).

    Bullet's compound-versus-triangle-mesh contacts jitter (a compound resting on a passive MESH
    plane never came to rest in 3.4 or 4.5), so MESH is used only where nothing simpler fits:
    flat objects (a ground plane or slab) are BOX, earlier piled objects keep their shape (their
    pieces as a compound), anything else is MESH (bowls, shelves: concave props)."""
    if pieces_of(ob):
        return 'COMPOUND'
    used = ob.get(PROP_SHAPE) or ob.get("infermod_shape")
    if used in ('CONVEX_HULL', 'MESH'):
        return used
    d = sorted(ob.dimensions)
    centered = max(abs(sum(c[i] for c in ob.bound_box)) / 8 for i in range(3)) <= 1e-3 * max(d[2], 1e-9)
    if centered and (d[2] > 0 and d[0] <= 0.02 * d[2] or ob.name.startswith("infermod_ground")):
        return 'BOX'  # Blender's BOX is the bounding box centered on the origin
    return 'MESH'


def add_ground(scene, z, half_size):
    """A temporary passive slab whose top face is at height ``z``."""
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    bm.transform(Matrix.Diagonal((2 * half_size, 2 * half_size, 1.0, 1.0)))
    me = bpy.data.meshes.new("infermod_ground")
    bm.to_mesh(me)
    bm.free()
    ob = bpy.data.objects.new("infermod_ground", me)
    ob.location.z = z - 0.5  # centered on its origin: Blender's BOX shape is centered there
    scene.collection.objects.link(ob)
    # A helper: drawn as its bounds only, so that it does not fill the view. (Hidden, it still
    # collides, but in 4.5 a heap of 30 on a hidden ground no longer came to rest.)
    ob.display_type = 'BOUNDS'
    ob.hide_render = True
    return ob


# --- the job ---------------------------------------------------------------------------------

class Job:
    """One pile/settle/push run. Iterate ``steps()`` (yields progress in [0, 1]); then the
    result is in ``self.result``. ``cancel()`` at any point restores the scene."""

    def __init__(self, context, objects, st: Settings, mode='PILE', batch_size=1, gap=0.1,
                 jitter=0.15, random_rotation=True, ground=True, ground_z=0.0, push=None):
        self.scene = context.scene
        if self.scene.rigidbody_world is not None:
            raise PileError("the scene already has a rigid body world; remove it first "
                            "(Scene properties > Rigid Body World)")
        self.objects = [o for o in objects if o.type == 'MESH' and o.get(PROP_PIECE) is None]
        if not self.objects:
            raise PileError("select mesh objects (or give a collection) to %s" % mode.lower())
        self.st, self.mode = st, mode
        self.batch_size, self.gap, self.jitter = batch_size, gap, jitter
        self.random_rotation, self.ground, self.ground_z = random_rotation, ground, ground_z
        self.push = push  # (point, direction, distance, frames, paddle size) for PUSH
        self.result = logic.PileResult()
        self.warnings: List[str] = []
        self.snapshot = Snapshot(self.scene)
        self.done = False
        self._at_rest = 0  # objects slower than the rest speed in the last frame

    # public ---------------------------------------------------------------------------------
    def run(self):
        """execute(): do the whole job now; restores the scene and re-raises on failure."""
        for _ in self.steps():
            pass
        return self.result

    def cancel(self):
        self.snapshot.restore()
        self.done = True

    def steps(self):
        t0 = time.perf_counter()
        try:
            yield from self._steps()
        except BaseException:
            self.snapshot.restore()
            raise
        self.result.seconds = time.perf_counter() - t0
        self.done = True

    # internals ------------------------------------------------------------------------------
    def _passives(self):
        mine = set(self.objects)
        return [o for o in self.scene.objects if o.type == 'MESH' and o not in mine
                and o.get(PROP_PIECE) is None and not o.hide_get() and o.name != "infermod_push"]

    def _steps(self):
        sc = self.scene
        groups = logic.batches(len(self.objects), self.batch_size) if self.mode == 'PILE' \
            else [range(len(self.objects))]
        total_frames = max(1, len(groups) * self.st.frame_limit)
        settled: List = []
        ground_obj = None
        if self.ground and self.mode != 'SETTLE':
            # no ground under a settle: it relaxes objects where they are
            span = 4.0 + sum(float(np.max(world_bbox(o)[1] - world_bbox(o)[0])) for o in self.objects)
            ground_obj = add_ground(sc, self.ground_z, span)
        frames_done = 0
        for bi, group in enumerate(groups):
            batch = [self.objects[i] for i in group]
            if self.mode == 'PILE':
                self._place(batch, settled, bi)
            movers = settled + batch
            passives = self._passives()
            setup_world(sc, self.st, gravity=self.mode != 'SETTLE')
            make_bodies(sc, movers, passives, self.st, self.result, self.warnings,
                        damping=1.0 if self.mode == 'SETTLE' else None)
            field = self._add_push_field() if self.mode == 'PUSH' else None
            for f, matrices in self._simulate(movers):
                frames_done += 1
                yield min(0.999, frames_done / total_frames), self._status(bi, len(groups), f, len(movers))
            clear_bodies(sc)
            if field is not None:
                action = field.animation_data.action if field.animation_data else None
                me = field.data
                bpy.data.objects.remove(field)
                bpy.data.meshes.remove(me)
                if action is not None and action.users == 0:
                    bpy.data.actions.remove(action)
            for ob in sorted(movers, key=depth):
                ob.matrix_world = matrices[ob]
            settled = movers
            self.result.batches += 1
        if sc.rigidbody_world is not None:
            remove_world(sc)
        if ground_obj is not None:
            me = ground_obj.data
            bpy.data.objects.remove(ground_obj)
            bpy.data.meshes.remove(me)
        sc.frame_set(self.snapshot.frame)
        for ob in settled:
            ob.matrix_world = ob.matrix_world  # keep the applied pose at the restored frame
        yield 1.0

    def _status(self, batch, batches, frame, movers):
        """What the status bar says while a batch runs."""
        where = "batch %d of %d, " % (batch + 1, batches) if batches > 1 else ""
        return "%sframe %d, %d of %d objects at rest" % (where, frame, self._at_rest, movers)

    def _heap_top(self, settled):
        tops = [world_bbox(o)[1][2] for o in settled + self._passives()]
        return max(tops) if tops else self.ground_z

    def _place(self, batch, settled, index):
        """The dissertation's insertion: the batch above the current top of the heap."""
        top = self._heap_top(settled)
        if settled:
            c = np.mean([(world_bbox(o)[0] + world_bbox(o)[1]) / 2 for o in settled], axis=0)[:2]
        else:
            c = np.zeros(2)
        if self.random_rotation:
            eulers = logic.random_rotations(len(batch), self.st.seed + 7919 * index)
            for ob, e in zip(batch, eulers):
                ob.rotation_mode = 'XYZ'
                ob.rotation_euler = e
        bpy.context.view_layer.update()
        sizes = [float(np.max(world_bbox(o)[1] - world_bbox(o)[0])) for o in batch]
        offsets = logic.drop_offsets(sizes, self.jitter, self.st.seed + index)
        for ob, off in zip(batch, offsets):
            lo, hi = world_bbox(ob)
            center = (lo + hi) / 2
            ob.location += Vector((c[0] + off[0] - center[0], c[1] + off[1] - center[1],
                                   top + self.gap - lo[2]))
        bpy.context.view_layer.update()

    def _add_push_field(self):
        """A kinematic paddle (a box ``size`` wide, centered at ``point``) that travels
        ``distance`` along ``direction`` over the push frames and back over as many again:
        the dissertation's push under a pile. (Force fields were tried first: in 3.4 and 4.5
        headless they did not move rigid bodies at all.)"""
        point, direction, distance, frames, size = self.push
        d = direction.normalized()
        bm = bmesh.new()
        bmesh.ops.create_cube(bm, size=size)
        me = bpy.data.meshes.new("infermod_push")
        bm.to_mesh(me)
        bm.free()
        paddle = bpy.data.objects.new("infermod_push", me)
        self.scene.collection.objects.link(paddle)
        paddle.rotation_euler = Vector((0, 0, 1)).rotation_difference(d).to_euler()
        for frame, travel in ((1, 0.0), (frames, distance), (2 * frames, 0.0)):
            paddle.location = Vector(point) + d * travel
            paddle.keyframe_insert("location", frame=frame)
        paddle.location = Vector(point)
        bpy.context.view_layer.update()
        add_rigid_bodies(self.scene, [paddle], 'PASSIVE')
        paddle.rigid_body.kinematic = True
        paddle.rigid_body.collision_shape = 'BOX'
        return paddle

    def _simulate(self, movers):
        """Steps frames 1.. until at rest or the frame limit; yields (frame, poses)."""
        sc, st = self.scene, self.st
        fps = sc.render.fps / sc.render.fps_base
        radii = np.array([0.5 * float(np.max(world_bbox(o)[1] - world_bbox(o)[0])) for o in movers])
        tracker = logic.RestTracker(st.rest_speed, st.rest_frames)
        min_frames = 2 * self.push[3] + 2 if self.push else 2
        sc.frame_set(1)
        prev = np.array([np.array(o.matrix_world) for o in movers])
        poses = {o: o.matrix_world.copy() for o in movers}
        for f in range(2, st.frame_limit + 2):
            sc.frame_set(f)
            cur = np.array([np.array(o.matrix_world) for o in movers])
            speeds = logic.speeds(prev, cur, radii, 1.0 / fps)
            self._at_rest = int(np.count_nonzero(speeds < st.rest_speed))
            rest = tracker.update(speeds)
            prev = cur
            poses = {o: o.matrix_world.copy() for o in movers}
            self.result.frames += 1
            yield f, poses
            if rest and f >= min_frames:
                self.result.at_rest = True
                break
        else:
            self.result.at_rest = False
        self.result.max_speed = tracker.last_max_speed
        if tracker.last_fastest >= 0:
            self.result.fastest = movers[tracker.last_fastest].name
