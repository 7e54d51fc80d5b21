"""infermod.reconstruct: recognize the template collection's meshes in the active point cloud
and add one object per object found, in a new "Reconstruction" collection.

Thin by design: gather the cloud and the templates (reconstruct_data.gather), run the native
work through modal_job (a worker thread from the UI, Esc cancels through the progress
callback; synchronous without a window), then write the found objects (reconstruct_data.
build_output). Nothing is added to the scene until the work has succeeded, so a failure or a
cancel leaves it unchanged (in step mode only a temporary translucent candidate comes and goes).

Step mode: after each candidate the operator waits; Enter accepts it, Backspace or Delete
rejects it, Esc cancels the whole run.
"""
import time
from functools import partial

import bpy
from bpy.props import BoolProperty, FloatProperty, StringProperty

from ... import core
from .. import reconstruct_data as rs
from ..modal_job import JobOperator, in_thread, redo_in_window, wait_for_key
from ..preferences import default_units
from ..prior_cache import cache_path
from ..reconstruct_settings import CORE_KEYS, SOLID_MESH, with_options
from ..wording import count, length_text, stop_reason

#: The last run's core.ReconstructResult and seconds (for tests and the panel).
last_result = None
last_seconds = 0.0

#: Step mode's answers: True keeps the candidate.
DECISION_KEYS = {'RET': True, 'NUMPAD_ENTER': True, 'BACK_SPACE': False, 'DEL': False}


@with_options()
class INFERMOD_OT_reconstruct(JobOperator, bpy.types.Operator):
    """Recognize the template collection's meshes in the active point cloud and add one object per object found (its solid, or an instance of the template), in a new collection"""

    bl_idname = "infermod.reconstruct"
    bl_label = "Reconstruct"
    bl_options = {'REGISTER', 'UNDO'}

    collection: StringProperty(name="Templates", default="",
                               description="Collection whose mesh objects are the templates (empty: the Infer panel's Templates)")
    time_limit: FloatProperty(name="Time Limit", default=0.0, min=0.0, soft_max=3600.0,
                              description="Seconds the setup and the search may compute (0 = no limit; in Step Mode the time you "
                                          "take to decide does not count); at the limit the objects found so far "
                                          "are kept and a note says the search stopped")
    use_vertices: BoolProperty(name="Use Mesh Vertices", default=False,
                               description="Accept an active mesh with faces and use its vertices as the point cloud")

    _inputs = None

    def execute(self, context):
        if self.step and not redo_in_window(self, context):
            self.report({'ERROR'}, "Step Mode needs Blender's window: it waits for Enter or Backspace, so it runs "
                                   "only when invoked from the UI (here the operator was executed without one)")
            return {'CANCELLED'}
        return super().execute(context)

    def job(self, context):
        self._t0 = time.perf_counter()
        units = default_units() if self.units == 'auto' else self.units
        inputs = self._inputs = rs.gather(context, self._template_collection(context), units, self.use_vertices)
        options, prior_cache = self._options(), cache_path() if self.use_cache else ""
        if self.step:
            return self._step_mode(context.scene, partial(_reconstructor, inputs, options, prior_cache, self.time_limit))
        return in_thread(partial(_reconstruct, inputs, options, prior_cache, self.time_limit))

    def job_done(self, context, result):
        global last_result, last_seconds
        coll, made = rs.build_output(context, self._inputs, result.objects, self.output)
        last_result, last_seconds = result, time.perf_counter() - self._t0
        for note in result.notes:
            self.report({'INFO'}, note)
        for o in result.objects:
            if o.solid_error:
                self.report({'WARNING'}, "%s: no solid (%s); the template's mesh is used" % (o.template, o.solid_error))
        where = " into '%s'" % coll.name if coll is not None else ""
        self.report({'INFO'}, "Reconstruct: %s%s, %s unexplained, in %.1f s (%s%s)" % (
            count(len(made), "object"), where, count(len(result.leftover), "point"), last_seconds,
            stop_reason(result.stats.get("stop_reason", "")),
            "; judged from the scan's viewpoint" if result.stats.get("viewpoint") else ""))
        return {'FINISHED'}

    def _options(self):
        """The one place the operator's properties become the core's options."""
        opts = core.ReconstructOptions(viewpoint=self._inputs.viewpoint,
                                       build_solids=self.output in SOLID_MESH and not self.step)
        for prop, key in CORE_KEYS.items():
            opts[key] = getattr(self, prop)
        if self.output in SOLID_MESH:
            opts["solid.mesh"] = SOLID_MESH[self.output]
        return opts

    # --- step mode --------------------------------------------------------------------------

    def _step_mode(self, scene, make_reconstructor):
        """The semi-automatic run: each candidate is shown and waits for Enter or Backspace."""
        rec = yield from in_thread(make_reconstructor)
        kept = []
        fit = rs.FitMeasure(self._inputs)
        try:
            obj = yield from in_thread(rec.next)
            while obj is not None:  # None: the evidence has run out
                rs.show_candidate(scene, self._inputs, obj)
                accept = yield from wait_for_key(DECISION_KEYS, "Candidate %d: %s. Enter accepts, Backspace "
                                                 "rejects, Esc cancels" % (len(kept) + 1, candidate_text(
                                                     obj, fit.rms(obj), scene.unit_settings)))
                rs.remove_candidate()
                if accept:
                    kept.append(obj)
                obj = yield from in_thread(partial(_answer, rec, obj, accept))
        finally:
            rs.remove_candidate()
        return (yield from in_thread(partial(_solids, rec, kept, self.output in SOLID_MESH)))

    def _template_collection(self, context):
        if self.collection:
            return self.collection
        settings = getattr(context.scene, "infermod_reconstruct", None)
        coll = settings.templates if settings is not None else None
        return coll.name if coll is not None else ""


def candidate_text(obj, rms, unit_settings):
    """A found object's scores in words: "Bunny, fit 0.12 mm, 64% of its visible surface
    supported (score 0.0016)"."""
    fit = ", fit %s" % length_text(rms, unit_settings) if rms is not None else ""
    return "%s%s, %d%% of its visible surface supported (score %.2g)" % (
        obj.template, fit, round(100 * obj.supported_share), obj.score)


# --- the native calls: they run in the worker thread, so they take plain data (no bpy) ---------

def _reconstruct(inputs, options, prior_cache, time_limit, progress):
    return core.reconstruct(inputs.positions, inputs.templates, options, progress, normals=inputs.normals,
                            prior_cache=prior_cache, units=inputs.units or "auto", time_limit=time_limit)


def _reconstructor(inputs, options, prior_cache, time_limit, progress):
    """Step mode's start: the analysis and calibration of reconstruct()."""
    return core.Reconstructor(inputs.positions, inputs.templates, options, progress, normals=inputs.normals,
                              prior_cache=prior_cache, units=inputs.units or "auto", time_limit=time_limit)


def _answer(rec, obj, accept, progress):
    """Keeps or discards a candidate, then searches the next."""
    if accept:
        rec.accept(obj)
    else:
        rec.reject(obj)
    return rec.next(progress)


def _solids(rec, kept, build, progress):
    """Step mode's end: the solids of the kept objects only (an object whose solid cannot be
    built keeps the reason and gets the template's mesh), then the result."""
    for obj in kept if build else ():
        try:
            rec.solid(obj, progress)
        except core.Cancelled:
            raise
        except core.InfermodError as e:
            obj.solid_error = str(e)
    return rec.result()
