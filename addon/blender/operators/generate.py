"""Generate (dissertation Ch. IV) in Blender: annotate a template, make a curve, generate.

infermod.annotate puts the selected vertices (Edit Mode) into the vertex group `infer_repeat`
or `infer_swap.<set>.<part>`; infermod.make_curve creates a poly curve (Hilbert, turtle walk,
random walk); infermod.generate reads the active template mesh and the selected curve (or a
Grease Pencil sketch, sketch_curve.py),
calls core.generate (all native work; through modal_job, so from the UI it runs in a worker
thread and Esc cancels) and adds the result as a new mesh object. The template and the curve
are never modified; nothing is created when generation fails or is cancelled.
"""
import re
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ... import core
from ..errors import error_text, user_error_types
from ..mesh_data import mesh_arrays, new_mesh
from ..modal_job import JobOperator, in_thread
from ..sketch_curve import is_sketch, sketch_polyline
from ..wording import count

REPEAT_GROUP = "infer_repeat"
SWAP_PREFIX = "infer_swap."
#: Custom property on generated objects: "<template>/<curve>/<seed>".
GENERATED_TAG = "infermod_generated"
#: A sketched stroke is simplified to within this share of the template's diagonal (sketch_curve.py).
SKETCH_TOLERANCE = 0.1


def template_annotations(ob) -> core.Annotations:
    """Annotations from the template's vertex groups (infer_repeat, infer_swap.<set>.<part>)."""
    names = {g.index: g.name for g in ob.vertex_groups}
    repeat, swap = [], {}
    wanted = {i for i, n in names.items() if n == REPEAT_GROUP or n.startswith(SWAP_PREFIX)}
    if not wanted:
        return core.Annotations()
    for v in ob.data.vertices:
        for g in v.groups:
            if g.group not in wanted or g.weight <= 0.0:
                continue
            name = names[g.group]
            if name == REPEAT_GROUP:
                repeat.append(v.index)
            else:
                rest = name[len(SWAP_PREFIX):]
                set_name, _, part = rest.rpartition(".")
                if not set_name:
                    raise ValueError("vertex group '%s' should be named infer_swap.<set>.<part>" % name)
                swap.setdefault(set_name, {}).setdefault(part, []).append(v.index)
    interchange = {}
    for set_name, parts in swap.items():
        if len(parts) < 2:
            raise ValueError("interchange set '%s' has only the part %s; add at least one more "
                             "(infer_swap.%s.<part>)" % (set_name, ", ".join(parts), set_name))
        interchange[set_name] = [parts[k] for k in sorted(parts)]
    return core.Annotations(repeat=repeat, interchange=interchange)


def curve_polyline(ob):
    """(points (N, 3) float64 in world space, tilt (N,), where (N,)) of the first spline of a
    curve object. Bezier splines are evaluated at their resolution; tilt is interpolated the
    same way. where[i] places point i on the user's control points: 0-based control point
    index plus the fraction of the way to the next one (what an error names, see
    in_control_points)."""
    splines = ob.data.splines
    if len(splines) == 0:
        raise ValueError("curve '%s' has no spline" % ob.name)
    sp = splines[0]
    if sp.use_cyclic_u:
        raise ValueError("curve '%s' is closed (cyclic); generate needs an open curve" % ob.name)
    pts, tilt, where = [], [], []
    if sp.type == 'BEZIER':
        from mathutils.geometry import interpolate_bezier
        bp = sp.bezier_points
        res = max(1, sp.resolution_u)
        for i in range(len(bp) - 1):
            a, b = bp[i], bp[i + 1]
            seg = interpolate_bezier(a.co, a.handle_right, b.handle_left, b.co, res + 1)
            for k, p in enumerate(seg[:-1] if i < len(bp) - 2 else seg):
                pts.append(tuple(p))
                w = k / res
                tilt.append((1 - w) * a.tilt + w * b.tilt)
                where.append(i + w)
        if len(bp) == 1:
            pts, tilt, where = [tuple(bp[0].co)], [bp[0].tilt], [0.0]
    else:
        for i, p in enumerate(sp.points):
            pts.append(tuple(p.co)[:3])
            tilt.append(p.tilt)
            where.append(float(i))
    p = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
    m = np.array(ob.matrix_world, dtype=np.float64)
    p = p @ m[:3, :3].T + m[:3, 3]
    # Drop repeated points (Bezier handles on the knots can make zero-length pieces).
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9 * max(1.0, float(np.ptp(p, axis=0).max()) if len(p) else 1.0)
    return p[keep], np.asarray(tilt, dtype=np.float64)[keep], np.asarray(where, dtype=np.float64)[keep]


#: Kinds of curve position a `where` holds: control point index (and fraction), or the share of
#: a sketched stroke's length.
CONTROL_POINTS, STROKE_SHARE = "control points", "stroke share"


def _control_points(where, first, last=None, kind=CONTROL_POINTS):
    """Names the stretch of the curve from sample first to sample last (or at sample first) in
    the user's 1-based control points, or in percent of a sketched stroke."""
    a = where[first] if 0 <= first < len(where) else None
    b = where[last] if last is not None and 0 <= last < len(where) else a
    if a is None or b is None:
        return None
    if kind == STROKE_SHARE:
        return "from %d%% to %d%% of the stroke" % (round(100 * a), round(100 * b)) if b > a else \
            "at %d%% of the stroke" % round(100 * a)
    lo, hi = int(np.floor(a + 1e-9)), int(np.ceil(b - 1e-9))
    if hi <= lo:
        return "at control point %d" % (lo + 1) if abs(a - lo) < 1e-9 else \
            "between control points %d and %d" % (lo + 1, lo + 2)
    return "between control points %d and %d" % (lo + 1, hi + 1)


def in_control_points(message, where, curve_name, kind=CONTROL_POINTS):
    """The core's curve error with its sample indices (points of the evaluated polyline, which
    the user never sees) replaced by the Bezier or poly control points they fall on (or by the
    share of a sketched stroke)."""
    def run(m):
        named = _control_points(where, int(m.group(1)), int(m.group(2)), kind)
        return "the straight run %s of '%s'" % (named, curve_name) if named else m.group(0)

    def segments(m):
        i, k = int(m.group(1)), int(m.group(2))
        a, b = _control_points(where, i, i + 1, kind), _control_points(where, k, k + 1, kind)
        return "(%s and %s)" % (a, b) if a and b else m.group(0)

    message = re.sub(r"the straight run from point (\d+) to point (\d+)", run, message)
    return re.sub(r"\(segments (\d+) and (\d+)\)", segments, message)

class INFERMOD_OT_annotate(bpy.types.Operator):
    """Mark the selected vertices of the template as the repeatable region or as one part of an interchangeable set"""

    bl_idname = "infermod.annotate"
    bl_label = "Annotate Template"
    bl_options = {'REGISTER', 'UNDO'}

    kind: EnumProperty(name="Region", items=(
        ('REPEAT', "Repeat", "The region repeated along the curve (vertex group infer_repeat)"),
        ('SWAP', "Interchange Part", "One part of a set of interchangeable parts (infer_swap.<set>.<part>)")),
        default='REPEAT')
    set_name: StringProperty(name="Set", description="Name of the interchange set", default="parts")
    part: IntProperty(name="Part", description="Index of the part within its set", default=0, min=0)

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == 'MESH' and context.mode == 'EDIT_MESH'

    def execute(self, context):
        ob = context.active_object
        bpy.ops.object.mode_set(mode='OBJECT')
        try:
            me = ob.data
            sel = np.zeros(len(me.vertices), dtype=bool)
            me.vertices.foreach_get("select", sel)
            ids = np.flatnonzero(sel).tolist()
            if not ids:
                self.report({'ERROR'}, "select the vertices of the region first (Edit Mode)")
                return {'CANCELLED'}
            if self.kind == 'REPEAT':
                name = REPEAT_GROUP
            else:
                if not self.set_name or "." in self.set_name:
                    self.report({'ERROR'}, "the set name must be non-empty and without '.'")
                    return {'CANCELLED'}
                name = "%s%s.%d" % (SWAP_PREFIX, self.set_name, self.part)
            group = ob.vertex_groups.get(name) or ob.vertex_groups.new(name=name)
            group.remove(list(range(len(me.vertices))))
            group.add(ids, 1.0, 'REPLACE')
            self.report({'INFO'}, "%d vertices in %s" % (len(ids), name))
            return {'FINISHED'}
        finally:
            bpy.ops.object.mode_set(mode='EDIT')


class INFERMOD_OT_make_curve(bpy.types.Operator):
    """Create a curve for Generate: a Hilbert curve, a self-avoiding turtle walk or a random walk (seeded)"""

    bl_idname = "infermod.make_curve"
    bl_label = "Make Curve"
    bl_options = {'REGISTER', 'UNDO'}

    kind: EnumProperty(name="Kind", items=(
        ('HILBERT', "Hilbert", "Hilbert space-filling curve"),
        ('TURTLE', "Turtle Walk", "Self-avoiding walk on a grid"),
        ('RANDOM', "Random Walk", "Random vertices joined in order")), default='HILBERT')
    order: IntProperty(name="Order", description="Hilbert curve order", default=2, min=1, max=6)
    steps: IntProperty(name="Steps", description="Turtle walk steps", default=12, min=1, max=10000)
    vertices: IntProperty(name="Vertices", description="Random walk vertex count", default=6, min=2, max=1000)
    three_d: BoolProperty(name="3D", description="Fill 3D space instead of the XY plane", default=False)
    step: FloatProperty(name="Step", description="Grid step (0 = 3 x the active mesh's cross-section, or 3)",
                        default=0.0, min=0.0, subtype='DISTANCE')
    seed: IntProperty(name="Seed", default=1, min=0)

    def execute(self, context):
        template = context.active_object if context.active_object and context.active_object.type == 'MESH' else None
        try:
            step = self.step
            if step <= 0:
                step = 3.0
                if template is not None and len(template.data.vertices):
                    v, _ = mesh_arrays(template)
                    step = core.default_curve_step(v)
            if self.kind == 'HILBERT':
                pts = core.hilbert_curve(self.order, step, self.three_d)
            elif self.kind == 'TURTLE':
                pts = core.turtle_walk(self.steps, step, self.three_d, self.seed)
            else:
                box = (3 * step * max(1.0, (self.vertices / 2) ** 0.5),) * 2 + (
                    (3 * step * max(1.0, (self.vertices / 2) ** 0.5)) if self.three_d else 0.0,)
                pts = core.random_walk(self.vertices, self.vertices, box, step, 2 * step / 3, 100.0, 200, self.seed)
        except user_error_types() as e:
            self.report({'ERROR'}, error_text(e))
            return {'CANCELLED'}
        data = bpy.data.curves.new("infer curve", type='CURVE')
        data.dimensions = '3D'
        sp = data.splines.new('POLY')
        sp.points.add(len(pts) - 1)
        co = np.hstack([pts, np.ones((len(pts), 1))]).astype(np.float32)
        sp.points.foreach_set("co", co.ravel())
        ob = bpy.data.objects.new("%s curve" % self.kind.title(), data)
        ob.location = context.scene.cursor.location
        context.collection.objects.link(ob)
        ob.select_set(True)
        if template is None:
            context.view_layer.objects.active = ob
        self.report({'INFO'}, "curve with %d points" % len(pts))
        return {'FINISHED'}


class INFERMOD_OT_generate(JobOperator, bpy.types.Operator):
    """Build a new closed mesh from the active template along the selected curve (repetition, interchange, clean joints)"""

    bl_idname = "infermod.generate"
    bl_label = "Generate"
    bl_options = {'REGISTER', 'UNDO'}

    sample_fraction: FloatProperty(
        name="Sample Spacing", description="Surface sample spacing as a fraction of the template's diagonal",
        default=1.0 / 50.0, min=0.002, max=0.2, precision=4)
    node_fraction: FloatProperty(
        name="Patch Spacing", description="Patch (graph node) spacing as a fraction of the template's diagonal",
        default=0.1, min=0.01, max=0.5, precision=3)
    seed: IntProperty(name="Seed", description="Seed of the sampling and the interchange picks", default=1, min=0)
    solid: EnumProperty(name="Solid", description="How the new mesh is built", default='SAMPLES', items=(
        ('SAMPLES', "Samples", "Mesh the placed surface samples (MLS + OpenVDB, the dissertation's method): "
                               "rounded edges, dense triangles"),
        ('FACES', "Faces", "Carry the template's own faces along the curve: sharp edges and flat faces kept; "
                           "not for templates with interchangeable parts or twisted curves")))

    @staticmethod
    def curve_of(context):
        """The selected curve, or Grease Pencil sketch, that is not the active template."""
        active = context.active_object
        curves = [o for o in context.selected_objects if (o.type == 'CURVE' or is_sketch(o)) and o is not active]
        return curves[0] if curves else None

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == 'MESH' and context.mode == 'OBJECT' and cls.curve_of(context) is not None

    def job(self, context):
        template, curve = context.active_object, self.curve_of(context)
        self._t0 = time.perf_counter()
        v, f = mesh_arrays(template)
        if len(f) == 0:
            raise ValueError("'%s' has no faces" % template.name)
        ann = template_annotations(template)
        diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
        if is_sketch(curve):
            pts, tilt, where = sketch_polyline(curve, SKETCH_TOLERANCE * diag, context.scene.frame_current)
            kind = STROKE_SHARE
        else:
            pts, tilt, where = curve_polyline(curve)
            kind = CONTROL_POINTS
        params = core.GenerateParams(sample_spacing=self.sample_fraction * diag,
                                     node_spacing=self.node_fraction * diag, seed=self.seed,
                                     solid=self.solid.lower())
        self._names = template.name, curve.name
        return self._generate(v, f, pts, ann, tilt, params, where, curve.name, kind)

    @staticmethod
    def _generate(v, f, pts, ann, tilt, params, where, curve_name, kind):
        try:
            return (yield from in_thread(lambda progress: core.generate(v, f, pts, ann, tilt, params, progress)))
        except core.InfermodError as e:
            text = in_control_points(str(e), where, curve_name, kind)
            if text == str(e) or isinstance(e, core.Cancelled):
                raise
            raise core.InfermodError(text) from e

    def job_done(self, context, r):
        template, curve = self._names
        me = new_mesh("%s generated" % template, r.vertices, r.faces)
        ob = bpy.data.objects.new(me.name, me)
        ob[GENERATED_TAG] = "%s/%s/%d" % (template, curve, self.seed)
        context.collection.objects.link(ob)
        for other in context.selected_objects:
            other.select_set(False)
        ob.select_set(True)
        context.view_layer.objects.active = ob
        self.report({'INFO'}, "Generated '%s' in %.1f s: %s, %s" % (
            ob.name, time.perf_counter() - self._t0, count(r.counts["repetitions"], "repetition"),
            count(len(r.faces), "face")))
        return {'FINISHED'}
