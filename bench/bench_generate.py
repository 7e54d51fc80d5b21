"""Generate benchmark (issue 7): the block template along three curves, end to end through the
binding, against Blender's own Array (fit to curve) + Curve modifiers on the same template and
curve in the same process: wall time, and whether each result is a closed manifold without
self-intersections (infermod's mesh_quality on both).

Run: .venv/bin/python bench/bench_generate.py [--markdown bench/out/generate.md] [--stage DIR]
(needs PyPI bpy in the venv for the Blender side; without it only infermod is timed).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from common import OUT, REPO, best_of_with_cpu, bpy_or_none, core_from, git_revision, machine, write_report
from mesh_checks import exact_self_intersections

sys.path.insert(0, os.path.join(REPO, "blend_examples"))
import generate_templates  # noqa: E402

CURVES = {
    "polyline, 3 bends of 90 deg (length 18)": np.array([[0, 0, 0], [6, 0, 0], [6, 6, 0], [12, 6, 0]], float),
    "Hilbert order 2, step 3 (length 45)": None,  # filled from the core
    "turtle walk, 12 steps of 3 (length 36)": None,
}


def blender_array_curve(bpy, v, f, pts):
    """Array (fit to the curve's length, copies merged) + Curve modifiers on a fresh object;
    returns (vertices, triangles) of the evaluated mesh."""
    me = bpy.data.meshes.new("bench template")
    me.from_pydata(v.astype(float).tolist(), [], f.tolist())
    ob = bpy.data.objects.new("bench template", me)
    cd = bpy.data.curves.new("bench curve", type='CURVE')
    cd.dimensions = '3D'
    sp = cd.splines.new('POLY')
    sp.points.add(len(pts) - 1)
    sp.points.foreach_set("co", np.hstack([pts, np.ones((len(pts), 1))]).astype(np.float32).ravel())
    cu = bpy.data.objects.new("bench curve", cd)
    bpy.context.collection.objects.link(cu)
    bpy.context.collection.objects.link(ob)
    t = time.perf_counter()
    arr = ob.modifiers.new("array", 'ARRAY')
    arr.fit_type = 'FIT_CURVE'
    arr.curve = cu
    arr.use_relative_offset = True
    arr.relative_offset_displace = (1.0, 0.0, 0.0)
    arr.use_merge_vertices = True
    arr.merge_threshold = 1e-4
    crv = ob.modifiers.new("curve", 'CURVE')
    crv.object = cu
    crv.deform_axis = 'POS_X'
    dg = bpy.context.evaluated_depsgraph_get()
    dg.update()
    ev = ob.evaluated_get(dg)
    m = ev.to_mesh()
    m.calc_loop_triangles()
    vv = np.empty(len(m.vertices) * 3, np.float32)
    m.vertices.foreach_get("co", vv)
    tt = np.empty(len(m.loop_triangles) * 3, np.int32)
    m.loop_triangles.foreach_get("vertices", tt)
    ev.to_mesh_clear()
    seconds = time.perf_counter() - t
    bpy.data.objects.remove(ob)
    bpy.data.objects.remove(cu)
    bpy.data.meshes.remove(me)
    bpy.data.curves.remove(cd)
    return vv.reshape(-1, 3), tt.reshape(-1, 3), seconds


def quality_text(q, exact):
    return "%s, %d component(s), %d self-intersecting edge(s) exact (Embree count %d)" % (
        "closed manifold" if q["watertight"] else "NOT closed (%d boundary, %d non-manifold edges)" % (
            q["boundary_edges"], q["nonmanifold_edges"]), q["components"], exact, q["self_intersections"])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--markdown", default=os.path.join(OUT, "generate.md"))
    ap.add_argument("--stage", default=None, help="add-on staging folder holding infermod/ (default build/addon_stage)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    core = core_from(args.stage)
    bpy = bpy_or_none()
    os.makedirs(OUT, exist_ok=True)
    load = os.getloadavg()[0]
    v, f, ann = generate_templates.block()
    a = core.annotations_from_json(ann)
    CURVES["Hilbert order 2, step 3 (length 45)"] = core.hilbert_curve(2, 3.0)
    CURVES["turtle walk, 12 steps of 3 (length 36)"] = core.turtle_walk(12, 3.0, seed=1)
    rows = []
    for name, pts in CURVES.items():
        wall, cpu, r = float("inf"), 0.0, None
        for _ in range(args.repeats):  # keep the fastest run's result, so its stage times match
            w, c, res = best_of_with_cpu(lambda: core.generate(v, f, pts, a), 1)
            if w < wall:
                wall, cpu, r = w, c, res
        q = core.mesh_quality(r.vertices, r.faces)
        row = {"curve": name, "ours_s": wall, "ours_cpu": cpu, "ours_faces": int(len(r.faces)),
               "ours_quality": quality_text(q, exact_self_intersections(r.vertices, r.faces)), "stages": r.seconds, "repetitions": r.counts["repetitions"],
               "fitted": r.counts["fitted_patches"], "steps": r.counts["petri_steps"], "samples": int(len(r.samples))}
        if bpy is not None:
            best = None
            for _ in range(args.repeats):
                bv, bt, s = blender_array_curve(bpy, v, f, pts)
                best = s if best is None or s < best else best
            bq = core.mesh_quality(bv, bt)
            row.update({"blender_s": best, "blender_faces": int(len(bt)), "blender_quality": quality_text(bq, exact_self_intersections(bv, bt)),
                        "blender_version": bpy.app.version_string})
        rows.append(row)
        print(json.dumps(row))
    lines = ["| curve | infermod wall s (CPU s) | infermod result | infermod stages (s) | Blender Array + Curve wall s | Blender result |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        st = r["stages"]
        lines.append("| %s | %.3f (%.2f) | %d faces, %s; %d repetitions, %d patches fitted in %d Petri steps | "
                     "sampling %.3f, fitting %.3f, articulation %.3f, solid %.3f | %s | %s |" % (
                         r["curve"], r["ours_s"], r["ours_cpu"], r["ours_faces"], r["ours_quality"], r["repetitions"],
                         r["fitted"], r["steps"], st["sampling"], st["fitting"], st["articulation"], st["solid"],
                         "%.3f" % r["blender_s"] if "blender_s" in r else "-",
                         "%d faces, %s" % (r["blender_faces"], r["blender_quality"]) if "blender_s" in r else "bpy not installed"))
    header = ("Machine: %s. Revision %s. Command: `.venv/bin/python bench/bench_generate.py`. Template: the block of "
              "`blend_examples/generate_templates.py` (2 x 1 x 1, 1280 triangles, the middle unit repeatable), default "
              "parameters (sample spacing = diagonal / 50, patch spacing = diagonal / 10, seed 1). infermod times are the "
              "best of %d end-to-end `core.generate` calls (template sampling, Petri net fitting, articulation, MLS + "
              "OpenVDB solid); Blender%s: the same template with an Array modifier (fit to curve, relative offset 1 along "
              "x, copies merged) and a Curve modifier on the same poly curve, timed from adding the modifiers to reading "
              "the evaluated mesh, best of %d. Quality of both outputs: infermod's mesh_quality (closed = every edge in two "
              "consistently oriented faces) and self-intersecting edges (edges crossing a face) from an exact "
              "double-precision check in this script, beside infermod's Embree count, which over-counts on flat "
              "near-coplanar regions. Load average at the start: "
              "%.1f. The dissertation reports about 16 s for its block example (sampling 2.2 s, fitting 0.9 s, solid 12.7 s); "
              "target here: under 0.5 s.\n\n" % (
                  machine(), git_revision(), args.repeats,
                  " %s" % rows[0]["blender_version"] if rows and "blender_version" in rows[0] else "", args.repeats, load))
    write_report(args.markdown, "generate.json", header, lines, rows)


if __name__ == "__main__":
    sys.exit(main())
