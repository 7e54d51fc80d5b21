"""infermod.pile / infermod.settle / infermod.push: rigid-body heaps with Blender's physics.

Thin by design: collect the objects, build a ``pile.sim.Job`` and run its steps through
modal_job: on the main thread (they step Blender's rigid-body simulation, and bpy is not
thread-safe), from a modal timer when invoked from the UI (Esc cancels), all at once in
execute() (also what ``-b`` runs, even for INVOKE_DEFAULT). A cancel or any failure restores
the scene (the job's snapshot), then reports once.
"""
import bpy
from bpy.props import BoolProperty, FloatProperty, FloatVectorProperty, IntProperty, StringProperty
from mathutils import Vector

from ..modal_job import JobOperator
from ..pile import decompose, logic, sim
from ..pile_settings import pile_properties, shared_properties
from ..wording import count

#: The last run's PileResult (for tests and the panel).
last_result = None


def _shared_properties(cls):
    """The physics options every operator here has (pile_settings.py), declared once for the three."""
    cls.__annotations__.update(shared_properties())
    return cls


def _settings(op):
    return sim.Settings(shape=op.shape, density=op.density, friction=op.friction,
                        restitution=op.restitution, decompose_threshold=op.decompose_threshold,
                        max_pieces=op.max_pieces, rest_speed=op.rest_speed,
                        rest_frames=op.rest_frames, frame_limit=op.frame_limit, seed=op.seed,
                        linear_damping=op.linear_damping, angular_damping=op.angular_damping,
                        substeps=op.substeps)


def _targets(op, context):
    if op.collection:
        coll = bpy.data.collections.get(op.collection)
        if coll is None:
            raise sim.PileError("no collection named %r" % op.collection)
        return list(coll.all_objects)
    return list(context.selected_objects)


class _PileOperator(JobOperator):
    """job() and job_done() around one sim.Job; subclasses make the job."""
    bl_options = {'REGISTER', 'UNDO'}

    def make_job(self, context):
        raise NotImplementedError

    def user_errors(self):
        # Only the refusals before the run; an error inside it (a mesh CoACD cannot take)
        # reads "<label> failed, scene unchanged: ...".
        return (sim.PileError,)

    def job(self, context):
        job = self.make_job(context)
        if self.shape == 'DECOMPOSE' and not decompose.available():
            self.report({'WARNING'}, "CoACD is not available, using convex hulls: %s"
                        % decompose.unavailable_reason())
        return _simulate(job)

    def job_done(self, context, job):
        global last_result
        last_result = r = job.result
        for w in job.warnings:
            self.report({'WARNING'}, w)
        if r.at_rest:
            state = "at rest after %s" % count(r.frames, "frame")
        else:
            state = "still moving after %s (fastest %.2f m/s)" % (count(r.frames, "frame"), r.max_speed)
        self.report({'INFO'}, "%s: %s %s, in %.1f s" % (self.bl_label, count(len(job.objects), "object"), state,
                                                         r.seconds))
        return {'FINISHED'}


def _simulate(job):
    """The work: one simulated frame per step. Closing it (Esc) or an error closes
    job.steps(), which restores the scene's snapshot."""
    yield from job.steps()
    return job


@_shared_properties
class INFERMOD_OT_pile(_PileOperator, bpy.types.Operator):
    """Drop the selected objects into a heap one by one (or in batches) above its current top, simulate until at rest, and keep the settled poses"""
    bl_idname = "infermod.pile"
    bl_label = "Pile"
    __annotations__ = pile_properties()

    def make_job(self, context):
        return sim.Job(context, _targets(self, context), _settings(self), mode='PILE',
                       batch_size=self.batch_size, gap=self.gap, jitter=self.jitter,
                       random_rotation=self.random_rotation, ground=self.ground, ground_z=self.ground_z)


@_shared_properties
class INFERMOD_OT_settle(_PileOperator, bpy.types.Operator):
    """Remove interpenetration between the selected objects with a short, heavily damped simulation without gravity, moving them as little as needed"""
    bl_idname = "infermod.settle"
    bl_label = "Settle"
    __annotations__ = {}

    def make_job(self, context):
        st = _settings(self)
        return sim.Job(context, _targets(self, context), st, mode='SETTLE', ground=False)


@_shared_properties
class INFERMOD_OT_push(_PileOperator, bpy.types.Operator):
    """Push the heap: a kinematic pusher moves from a point along a direction and back, then the heap is simulated until at rest or the frame limit"""
    bl_idname = "infermod.push"
    bl_label = "Push"
    __annotations__ = {
        "point": FloatVectorProperty(name="Point", default=(0.0, 0.0, -0.3), subtype='TRANSLATION',
                                     description="Where the pusher starts (its center)"),
        "direction": FloatVectorProperty(name="Direction", default=(0.0, 0.0, 1.0), subtype='DIRECTION'),
        "distance": FloatProperty(name="Distance", default=0.5, min=0.0, unit='LENGTH',
                                  description="How far the pusher travels before it goes back"),
        "size": FloatProperty(name="Pusher Size", default=0.5, min=1e-3, unit='LENGTH'),
        "push_frames": IntProperty(name="Push Frames", default=10, min=1,
                                   description="Frames out (and as many back)"),
        "ground": BoolProperty(name="Add Ground", default=True),
        "ground_z": FloatProperty(name="Ground Height", default=0.0, unit='LENGTH'),
    }

    def make_job(self, context):
        push = (Vector(self.point), Vector(self.direction), self.distance, self.push_frames, self.size)
        return sim.Job(context, _targets(self, context), _settings(self), mode='PUSH',
                       ground=self.ground, ground_z=self.ground_z, push=push)


class INFERMOD_OT_export_physics(bpy.types.Operator):
    """Export the scene's meshes (or the selection) with UCX_<name>_NN collision nodes and mass/friction extras (.glb, .dae, .usd by extension)"""
    bl_idname = "infermod.export_physics"
    bl_label = "Export with Collision"
    bl_options = {'REGISTER'}

    filepath: StringProperty(subtype='FILE_PATH', default="")
    selected_only: BoolProperty(name="Selected Only", default=False)
    filter_glob: StringProperty(default="*.glb;*.gltf;*.dae;*.usd;*.usda;*.usdc", options={'HIDDEN'})

    def invoke(self, context, event):
        if not self.filepath:
            self.filepath = "environment.glb"
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        from ..pile import export
        objects = None
        if self.selected_only:
            objects = [o for o in context.selected_objects
                       if o.type == 'MESH' and o.get(sim.PROP_PIECE) is None]
        try:
            names = export.export_scene(bpy.path.abspath(self.filepath), objects)
        except (ValueError, RuntimeError) as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        pieces = sum(n.startswith(logic.COLLISION_PREFIX) for n in names)
        self.report({'INFO'}, "Exported %s with %s to %s" % (
            count(len(names) - pieces, "object"), count(pieces, "collision shape"), bpy.path.basename(self.filepath)))
        return {'FINISHED'}
