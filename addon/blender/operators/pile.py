"""infermod.pile / infermod.settle / infermod.push: rigid-body heaps with Blender's physics.

Thin by design: collect the objects, build a ``pile.sim.Job`` and run its steps through
modal_job: on the main thread (they step Blender's rigid-body simulation, and bpy is not
thread-safe), from a modal timer when invoked from the UI (Esc cancels), all at once in
execute() (also what ``-b`` runs, even for INVOKE_DEFAULT). A cancel or any failure restores
the scene (the job's snapshot), then reports once.
"""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, StringProperty
from mathutils import Vector

from ..modal_job import JobOperator
from ..pile import decompose, sim

#: The last run's PileResult (for tests and the panel).
last_result = None


def _shared_properties(cls):
    """The physics options every operator here has, declared once for the three."""
    ann = cls.__annotations__
    ann["shape"] = EnumProperty(name="Collision", items=sim.SHAPES, default='CONVEX_HULL',
                                description="Collision shape of each object (an object's "
                                "'infermod_shape' custom property overrides it)")
    ann["density"] = FloatProperty(name="Density", default=500.0, min=1e-3, unit='NONE',
                                   description="kg/m^3; mass = mesh volume x density")
    ann["friction"] = FloatProperty(name="Friction", default=0.5, min=0.0, max=1.0)
    ann["restitution"] = FloatProperty(name="Bounciness", default=0.0, min=0.0, max=1.0)
    ann["decompose_threshold"] = FloatProperty(name="Concavity", default=0.05, min=0.01, max=1.0,
                                               description="CoACD concavity threshold (smaller = more pieces)")
    ann["max_pieces"] = IntProperty(name="Max Pieces", default=12, min=1, max=64)
    ann["rest_speed"] = FloatProperty(name="Rest Speed", default=0.05, min=0.0,
                                      description="m/s: at rest when every object is slower for Rest Frames frames")
    ann["rest_frames"] = IntProperty(name="Rest Frames", default=10, min=1)
    ann["frame_limit"] = IntProperty(name="Frame Limit", default=250, min=2,
                                     description="Frames per batch at most")
    ann["linear_damping"] = FloatProperty(name="Damping", default=0.1, min=0.0, max=1.0,
                                          description="Linear velocity lost per second")
    ann["angular_damping"] = FloatProperty(name="Spin Damping", default=0.6, min=0.0, max=1.0,
                                           description="Angular velocity lost per second (stops rocking)")
    ann["substeps"] = IntProperty(name="Substeps", default=20, min=1, max=100,
                                  description="Simulation steps per frame (fewer: faster, objects sink under load)")
    ann["seed"] = IntProperty(name="Seed", default=0, min=0)
    ann["collection"] = StringProperty(name="Collection", default="",
                                       description="Use this collection's meshes instead of the selection")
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
        self.report({'INFO'}, "%s: %d objects, %d frames in %.2f s, %s (max speed %.3f m/s)"
                    % (self.bl_label, len(job.objects), r.frames, r.seconds,
                       "at rest" if r.at_rest else "frame limit reached", r.max_speed))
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
    __annotations__ = {
        "batch_size": IntProperty(name="Batch Size", default=1, min=0,
                                  description="Objects dropped together (0 = all at once)"),
        "gap": FloatProperty(name="Drop Gap", default=0.1, min=0.0, unit='LENGTH',
                             description="Height above the heap's top to drop from"),
        "jitter": FloatProperty(name="Jitter", default=0.15, min=0.0, max=1.0,
                                description="Random horizontal offset, fraction of the object size"),
        "random_rotation": BoolProperty(name="Random Rotation", default=True),
        "ground": BoolProperty(name="Add Ground", default=True,
                               description="A temporary passive ground at Ground Height"),
        "ground_z": FloatProperty(name="Ground Height", default=0.0, unit='LENGTH'),
    }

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
        self.report({'INFO'}, "wrote %d nodes to %s" % (len(names), self.filepath))
        return {'FINISHED'}
