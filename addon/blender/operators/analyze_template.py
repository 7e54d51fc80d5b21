"""infermod.analyze_template: the active mesh analyzed into priors (Algorithm 1), shown
as two point overlays, the samples colored by feature-density weight (Eq. 3.5) and by
ambient-occlusion weight (Eq. 3.6), lighter meaning higher (the pictures of Fig. 16): what the
matcher will trust.

Thin by design: gather the mesh with foreach_get, call core.analyze_cached (all native work)
through modal_job (a worker thread from the UI, with progress and Esc; synchronous without a
window), build the overlays with cloud_object.create_cloud_object, report. Nothing is created
before the analysis has succeeded.
"""
import time
from functools import partial

import bpy
import numpy as np
from bpy.props import BoolProperty, FloatProperty, IntProperty

from ... import core
from ..cloud_object import create_cloud_object
from ..mesh_data import mesh_arrays
from ..modal_job import JobOperator, in_thread
from ..prior_cache import cache_path
from ..wording import count

#: Custom property on an overlay object: "<template name>/<feature|occlusion>".
OVERLAY_TAG = "infermod_prior_overlay"
WEIGHT_ATTRIBUTE = "infer_weight"


def weight_colors(w: np.ndarray) -> np.ndarray:
    """(N,) weights in [0, 1] as (N, 3) linear gray, lighter = higher (0 stays faintly visible)."""
    g = (0.03 + 0.97 * np.clip(np.asarray(w, np.float64), 0.0, 1.0)).astype(np.float32)
    return np.repeat(g[:, None], 3, axis=1)


class INFERMOD_OT_analyze_template(JobOperator, bpy.types.Operator):
    """Analyze the active mesh as a template (samples, patches, signatures, weights, neighbor graph) and show its samples colored by feature and by occlusion weight"""

    bl_idname = "infermod.analyze_template"
    bl_label = "Analyze Template"
    bl_options = {'REGISTER', 'UNDO'}

    samples: IntProperty(
        name="Samples", description="Number of priors (0 = spaced by the support radius)",
        default=0, min=0, soft_max=5000)
    delta_fraction: FloatProperty(
        name="Support Radius", description="Support radius delta as a fraction of the bounding-box diagonal",
        default=0.05, min=0.001, max=1.0, precision=3)
    alpha: FloatProperty(
        name="Support Angle", description="Faces whose normals deviate more than this from the sample's are "
                                          "left out of its patch (degrees, Eq. 3.1)",
        default=95.0, min=1.0, max=180.0)
    omega: IntProperty(name="Moment Order", description="Moments up to this order form the signature (Eq. 3.3)",
                       default=5, min=1, max=16)
    seed: IntProperty(name="Seed", description="Seed of every random choice", default=1, min=0)
    use_cache: BoolProperty(
        name="Use Cache", description="Reuse the stored analysis when the mesh and parameters are unchanged",
        default=True)
    point_radius: FloatProperty(
        name="Point Radius", description="Display radius of the samples (0 = a fifth of the support radius)",
        default=0.0, min=0.0, soft_max=1.0, precision=4, subtype='DISTANCE')

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == 'MESH'

    def job(self, context):
        ob = context.active_object
        self._t0 = time.perf_counter()
        self._name = ob.name
        v, f = mesh_arrays(ob)
        if len(f) == 0:
            raise ValueError("'%s' has no faces to analyze" % ob.name)
        params = core.AnalysisParams(samples=self.samples, delta_fraction=self.delta_fraction, alpha=self.alpha,
                                     omega=self.omega, seed=self.seed)
        return in_thread(partial(_analyze, ob.name, v, f, params, cache_path() if self.use_cache else ""))

    def job_done(self, context, analyzed):
        priors, reused = analyzed
        ob = bpy.data.objects.get(self._name)
        if ob is None:
            raise ValueError("'%s' was removed while it was analyzed" % self._name)
        # Overlays in world space, replacing those of an earlier run on this template.
        for other in [o for o in bpy.data.objects if str(o.get(OVERLAY_TAG, "")).startswith(ob.name + "/")]:
            bpy.data.objects.remove(other)
        m = np.array(ob.matrix_world, dtype=np.float64)
        pos = (priors.samples.astype(np.float64) @ m[:3, :3].T + m[:3, 3]).astype(np.float32)
        nrm = priors.normals.astype(np.float64) @ np.linalg.inv(m[:3, :3])
        nrm = (nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-30)).astype(np.float32)
        scale = float(np.cbrt(abs(np.linalg.det(m[:3, :3])))) or 1.0
        radius = self.point_radius if self.point_radius > 0 else 0.2 * priors.delta * scale
        made = []
        for kind, w in (("feature", priors.feature_weights), ("occlusion", priors.occlusion_weights)):
            overlay = create_cloud_object(context, "%s %s weight" % (ob.name, kind), pos, nrm, weight_colors(w), radius)
            attr = overlay.data.attributes.new(name=WEIGHT_ATTRIBUTE, type='FLOAT', domain='POINT')
            attr.data.foreach_set("value", np.asarray(w, np.float32))
            overlay[OVERLAY_TAG] = "%s/%s" % (ob.name, kind)
            made.append(overlay)
        made[1].hide_set(True)  # one picture at a time; the occlusion overlay is one click away
        for other in context.view_layer.objects.selected:
            other.select_set(False)
        ob.select_set(True)
        context.view_layer.objects.active = ob
        self.report({'INFO'}, "Analyzed '%s'%s in %.1f s: %s. Added '%s' (lighter = more distinctive) and "
                    "'%s' (hidden; lighter = more often seen)" % (
                        ob.name, " (from the cache)" if reused else "", time.perf_counter() - self._t0,
                        count(len(priors), "surface patch", "surface patches"), made[0].name, made[1].name))
        return {'FINISHED'}


def _analyze(name, vertices, faces, params, prior_cache, progress):
    """The native analysis (in the worker thread: plain data only). Returns (priors, reused)."""
    if prior_cache:
        priors, reused, _problem = core.analyze_cached(prior_cache, name, vertices, faces, params, progress)
        return priors, reused
    return core.analyze(vertices, faces, params, progress), False
