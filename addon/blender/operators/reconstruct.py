"""infermod.reconstruct: recognize the template collection's meshes in the active point cloud
and add one object per object found, in a new "Reconstruction" collection.

What runs where: the native work (template analysis, calibration, the scene loop, the solids)
runs in a worker thread (the core releases the GIL), one call at a time; a modal timer on the
main thread shows its progress and reads Esc, which cancels through the progress callback.
Nothing is added to the scene until the end, so a failure or a cancel leaves it unchanged (in
step mode only a temporary wireframe candidate comes and goes). Without a window (``blender
-b``, the bpy module) execute() runs the same calls synchronously.

Step mode: after each candidate the operator waits; Enter accepts it, Backspace or Delete
rejects it, Esc cancels the whole run.
"""
import threading
import time

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ... import core
from .. import reconstruct_data as rs
from ..errors import user_error_types
from .analyze_template import cache_path

#: The last run's core.ReconstructResult and seconds (for tests and the panel).
last_result = None
last_seconds = 0.0

OUTPUTS = [('SOLID', "Solid", "The reconstructed closed mesh of each object"),
           ('INSTANCE', "Instance", "The template's own mesh data (shared) at each object's pose")]
REMOVALS = [('surface', "Surface", "Points near the posed surface leave the cloud (accurate)"),
            ('box', "Box", "Points inside the posed bounding box leave the cloud (fast)")]
GROUNDS = [('auto', "Auto", "Remove the dominant plane when it holds at least 15% of the points"),
           ('on', "On", "Always remove the dominant plane"), ('off', "Off", "Keep every point")]
ACCEPT_KEYS, REJECT_KEYS = {'RET', 'NUMPAD_ENTER'}, {'BACK_SPACE', 'DEL'}


class _Worker:
    """Runs one callable at a time in a thread; the modal timer polls done()."""

    def __init__(self):
        self.thread = None
        self.value = self.error = None
        self.fraction, self.message = 0.0, ""
        self.cancel = False

    def progress(self, fraction, message):
        """The core's progress callback (called in the worker thread: no bpy here)."""
        self.fraction, self.message = float(fraction), str(message)
        return not self.cancel

    def start(self, fn):
        self.value = self.error = None

        def run():
            try:
                self.value = fn()
            except BaseException as e:  # handed to the main thread
                self.error = e

        self.thread = threading.Thread(target=run, name="infermod reconstruct", daemon=True)
        self.thread.start()

    def done(self):
        return self.thread is None or not self.thread.is_alive()


class INFERMOD_OT_reconstruct(bpy.types.Operator):
    """Recognize the template collection's meshes in the active point cloud and add one object per object found (its solid, or an instance of the template), in a new collection"""

    bl_idname = "infermod.reconstruct"
    bl_label = "Reconstruct"
    bl_options = {'REGISTER', 'UNDO'}

    collection: StringProperty(name="Templates", default="",
                               description="Collection whose mesh objects are the templates (empty: the Infer panel's Templates)")
    output: EnumProperty(name="Output", items=OUTPUTS, default='SOLID')
    step: BoolProperty(name="Step Mode", default=False,
                       description="Accept (Enter) or reject (Backspace) each object before it is kept")
    delta_fraction: FloatProperty(name="Support Radius", default=0.05, min=0.001, max=1.0, precision=3,
                                  description="Support radius delta as a fraction of each template's diagonal")
    ring: IntProperty(name="Ring", default=2, min=0, max=2, description="Ring size r_max of Eq. 3.9")
    tol_root: FloatProperty(name="Root Tolerance", default=0.0, min=0.0, max=1.0,
                            description="Starting root tolerance (0 = calibrated per template)")
    tol_ring: FloatProperty(name="Ring Tolerance", default=0.0, min=0.0, max=1.0,
                            description="Starting ring tolerance (0 = calibrated per template)")
    removal: EnumProperty(name="Removal", items=REMOVALS, default='surface')
    ground: EnumProperty(name="Ground", items=GROUNDS, default='auto')
    estimate_scale: BoolProperty(name="Estimate Scale", default=False, description="Refine each object's scale")
    max_objects: IntProperty(name="Max Objects", default=0, min=0, description="Stop after this many (0 = no limit)")
    sweep: BoolProperty(name="Point-Pair Sweep", default=True,
                        description="After the patch search, look for sparsely scanned objects in the leftover clusters")
    seed: IntProperty(name="Seed", default=1, min=0)
    use_cache: BoolProperty(name="Use Cache", default=True,
                            description="Reuse stored template analyses when the mesh and parameters are unchanged")

    _worker = None
    _inputs = None
    _timer = None

    # --- the native calls, the same in both paths ----------------------------------------

    def _options(self):
        opts = core.ReconstructOptions(delta_fraction=self.delta_fraction, removal=self.removal, ground=self.ground,
                                       max_objects=self.max_objects, seed=self.seed, build_solids=self.output == 'SOLID',
                                       viewpoint=self._inputs.viewpoint if self._inputs is not None else None)
        opts.search.ring, opts.search.tol_root, opts.search.tol_ring = self.ring, self.tol_root, self.tol_ring
        opts.structure.estimate_scale = self.estimate_scale
        opts.sweep.enabled = self.sweep
        return opts

    def _run_all(self, progress):
        i = self._inputs
        return core.reconstruct(i.positions, i.templates, self._options(), progress, normals=i.normals,
                                prior_cache=cache_path() if self.use_cache else "")

    def _make_stepper(self, progress):
        i = self._inputs
        opts = self._options()
        opts.build_solids = False  # built per accepted object at the end
        return core.Reconstructor(i.positions, i.templates, opts, progress, normals=i.normals,
                                  prior_cache=cache_path() if self.use_cache else "")

    def _solids(self, rec, kept, progress):
        for obj in kept:
            if self.output == 'SOLID':
                try:
                    rec.solid(obj, progress)
                except core.Cancelled:
                    raise
                except core.InfermodError as e:
                    obj.solid_error = str(e)
        return rec.result()

    def _finish(self, context, result):
        global last_result, last_seconds
        coll, made = rs.build_output(context, self._inputs, result.objects, self.output)
        last_result, last_seconds = result, time.perf_counter() - self._t0
        for o in result.objects:
            if o.solid_error:
                self.report({'WARNING'}, "%s: no solid (%s); the template's mesh is used" % (o.template, o.solid_error))
        self.report({'INFO'}, "Reconstruct: %d objects into '%s', %d points unexplained, in %.1f s (%s%s)" % (
            len(made), coll.name, len(result.leftover), last_seconds, result.stats.get("stop_reason", ""),
            "; judged from the scan's viewpoint" if result.stats.get("viewpoint") else ""))
        return {'FINISHED'}

    def _template_collection(self, context):
        if self.collection:
            return self.collection
        settings = getattr(context.scene, "infermod_reconstruct", None)
        coll = settings.templates if settings is not None else None
        return coll.name if coll is not None else ""

    def _start(self, context):
        self._t0 = time.perf_counter()
        self._inputs = rs.gather(context, self._template_collection(context))

    # --- synchronous (no window) ------------------------------------------------------------

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        try:
            self._start(context)
            if self.step:
                raise ValueError("Step Mode needs Blender's window: it waits for Enter or Backspace, so it runs "
                                 "only when invoked from the UI (here the operator was executed without one)")
            result = self._run_all(lambda f, _m: wm.progress_update(int(1000 * f)))
            return self._finish(context, result)
        except user_error_types() as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        finally:
            wm.progress_end()

    # --- modal: worker thread, timer, Esc ---------------------------------------------------

    def invoke(self, context, event):
        if context.window is None or bpy.app.background:
            return self.execute(context)
        try:
            self._start(context)
        except user_error_types() as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        w = self._worker = _Worker()
        self._rec, self._kept, self._candidate = None, [], None
        self._phase = 'SETUP' if self.step else 'RUN'
        w.start((lambda: self._make_stepper(w.progress)) if self.step else (lambda: self._run_all(w.progress)))
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _status(self, context, text):
        if context.workspace is not None:
            context.workspace.status_text_set(text)

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        self._status(context, None)
        rs.remove_candidate()

    def _fail(self, context, text):
        self._end(context)
        self.report({'WARNING'} if text.startswith("cancelled") else {'ERROR'}, "Reconstruct %s; scene unchanged" % text)
        return {'CANCELLED'}

    def modal(self, context, event):
        w = self._worker
        if event.type == 'ESC' and event.value == 'PRESS':
            if w.done():
                return self._fail(context, "cancelled")
            w.cancel = True  # the core stops at its next progress call; the timer sees Cancelled
            return {'RUNNING_MODAL'}
        if self._phase == 'DECIDE' and event.value == 'PRESS' and event.type in ACCEPT_KEYS | REJECT_KEYS:
            obj, accept = self._candidate, event.type in ACCEPT_KEYS
            rs.remove_candidate()
            if accept:
                self._kept.append(obj)
            self._phase = 'NEXT'
            w.start(lambda: (self._rec.accept(obj) if accept else self._rec.reject(obj), self._rec.next(w.progress))[1])
            return {'RUNNING_MODAL'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        if not w.done():
            context.window_manager.progress_update(int(1000 * w.fraction))
            self._status(context, "Reconstruct: %s (%d%%), Esc cancels" % (w.message, int(100 * w.fraction)))
            return {'RUNNING_MODAL'}
        if self._phase == 'DECIDE':
            return {'RUNNING_MODAL'}
        if w.cancel or w.error is not None:
            if w.cancel or isinstance(w.error, core.Cancelled):
                return self._fail(context, "cancelled")
            if isinstance(w.error, user_error_types()):
                return self._fail(context, "failed: %s" % w.error)
            return self._fail(context, "failed: %s: %s" % (type(w.error).__name__, w.error))
        return self._advance(context, w.value)

    def _advance(self, context, value):
        """The worker finished its call; start the next one or finish."""
        w = self._worker
        if self._phase == 'RUN':
            return self._done(context, value)
        if self._phase == 'SETUP':
            self._rec = value
            self._phase = 'NEXT'
            w.start(lambda: self._rec.next(w.progress))
            return {'RUNNING_MODAL'}
        if self._phase == 'NEXT':
            if value is None:  # the evidence has run out: build the kept objects' solids
                self._phase = 'SOLIDS'
                kept = list(self._kept)
                w.start(lambda: self._solids(self._rec, kept, w.progress))
                return {'RUNNING_MODAL'}
            self._candidate = value
            self._phase = 'DECIDE'
            rs.show_candidate(context, self._inputs, value)
            self._status(context, "Candidate %d: %s, score %.2f (%d patches fitted). Enter accepts, "
                                  "Backspace rejects, Esc cancels" % (
                                      len(self._kept) + 1, value.template, value.score, value.patches_fitted))
            return {'RUNNING_MODAL'}
        return self._done(context, value)  # SOLIDS

    def _done(self, context, result):
        self._end(context)
        try:
            return self._finish(context, result)
        except user_error_types() as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}


class INFERMOD_PG_reconstruct(bpy.types.PropertyGroup):
    """The Infer panel's Reconstruct settings (scene.infermod_reconstruct), passed to the operator."""

    templates: bpy.props.PointerProperty(name="Templates", type=bpy.types.Collection,
                                         description="Collection whose mesh objects are the templates")
    output: EnumProperty(name="Output", items=OUTPUTS, default='SOLID')
    step: BoolProperty(name="Step Mode", default=False,
                       description="Accept (Enter) or reject (Backspace) each object before it is kept")
    ring: IntProperty(name="Ring", default=2, min=0, max=2, description="Ring size r_max of Eq. 3.9")
    removal: EnumProperty(name="Removal", items=REMOVALS, default='surface')
    ground: EnumProperty(name="Ground", items=GROUNDS, default='auto')
    max_objects: IntProperty(name="Max Objects", default=0, min=0, description="Stop after this many (0 = no limit)")
    sweep: BoolProperty(name="Point-Pair Sweep", default=True,
                        description="After the patch search, look for sparsely scanned objects in the leftover clusters")


#: The panel's settings copied onto the operator it draws.
PANEL_FIELDS = ("output", "step", "ring", "removal", "ground", "max_objects", "sweep")
