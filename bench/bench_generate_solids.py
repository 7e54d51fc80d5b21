"""Generate's two solids (issue 20, "crisp generated solids"): the samples solid (MLS + OpenVDB,
the dissertation's) and the faces solid (the template's own triangles carried along the curve),
beside Blender's Array (fit to curve) + Curve modifiers, on the block template along Blender's
default Bezier (scaled by 4, evaluated at its default resolution 12) and along a polyline with
three 90-degree bends.

Measured against the ideal bent solid, built here independently of the core: the square section
swept along the same polyline with a rotation-minimizing frame, mitered at every vertex (the
section placed on the bisection plane). Per result:
- Hausdorff distance (and the 99th percentile of both one-sided distances) between the surfaces,
  from 200k area-weighted samples on each, with Open3D's RaycastingScene;
- face count over the template tiled along the curve (head + n slabs + tail, its own faces);
- dihedral angle at the ideal's four corner lines away from joints (farther than the section's
  half-diagonal + half its side from any vertex where the curve turns by 30 degrees or more, and
  the half-diagonal + 0.25 from the ends):
  at each probe, 180 minus the largest normal turn over the mesh edges within 0.1 of it.

Run: .venv/bin/python bench/bench_generate_solids.py [--markdown bench/out/generate_solids.md]
(Blender's side needs PyPI bpy in the venv; without it that column is left out).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from common import OUT, REPO, bpy_or_none, core_from, git_revision, machine, write_report
from mesh_checks import dihedrals, surface_distances

sys.path.insert(0, os.path.join(REPO, "blend_examples"))
import generate_templates  # noqa: E402

SHARP_TURN_DEGREES = 30.0  # curve vertices turning at least this much are joints for the dihedral probes
PROBE_RADIUS = 0.1  # mesh edges this close to a probe count for its dihedral
SAMPLES = 200_000


def bezier_default_x4(resolution=12):
    """Blender's default Bezier curve (bpy.ops.curve.primitive_bezier_curve_add) scaled by 4 and
    evaluated as Blender does (resolution + 1 points per span, uniform in the parameter)."""
    p0, p1, p2, p3 = (np.array(p, float) * 4 for p in ((-1, 0, 0), (-0.5, 0.5, 0), (0, 0, 0), (1, 0, 0)))
    t = np.linspace(0, 1, resolution + 1)[:, None]
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t ** 2 * p2 + t ** 3 * p3


CURVES = {
    "Blender's default Bezier x4 (13 points, length %.2f)": bezier_default_x4(),
    "polyline, 3 bends of 90 deg (length %.0f)": np.array([[0, 0, 0], [6, 0, 0], [6, 6, 0], [12, 6, 0]], float),
}


def rotate(v, axis, angle):
    """Rodrigues' rotation of v about the unit axis."""
    return v * np.cos(angle) + np.cross(axis, v) * np.sin(angle) + axis * axis.dot(v) * (1 - np.cos(angle))


def ideal_sweep(points, half):
    """The square section [-half, half]^2 swept along the polyline, mitered at every vertex:
    (vertices, triangles, corner loops). The frame starts with binormal = world up and turns at
    each vertex about t_prev x t_next by the turn angle (rotation-minimizing for a polyline)."""
    t = np.diff(points, axis=0)
    t /= np.linalg.norm(t, axis=1)[:, None]
    up = np.array([0.0, 0.0, 1.0])
    b = up - up.dot(t[0]) * t[0]
    b /= np.linalg.norm(b)
    n = np.cross(b, t[0])
    frames = [(n, b)]
    for i in range(1, len(t)):
        ax = np.cross(t[i - 1], t[i])
        s = np.linalg.norm(ax)
        if s > 1e-12:
            ang = np.arctan2(s, t[i - 1].dot(t[i]))
            n, b = rotate(n, ax / s, ang), rotate(b, ax / s, ang)
        frames.append((n, b))
    corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
    loops = []
    for j, p in enumerate(points):
        # The incoming segment's frame and tangent (the outgoing pair gives the same points).
        n, b = frames[max(j - 1, 0)]
        if 0 < j < len(points) - 1:
            m = t[j - 1] + t[j]
            m /= np.linalg.norm(m)
            loop = [p + y * n + z * b - (y * n + z * b).dot(m) / t[j - 1].dot(m) * t[j - 1] for y, z in corners]
        else:
            loop = [p + y * n + z * b for y, z in corners]
        loops.append(np.array(loop))
    v = np.concatenate(loops)
    tri = []
    for j in range(len(loops) - 1):
        for k in range(4):
            a, c = 4 * j + k, 4 * j + (k + 1) % 4
            tri += [[a, a + 4, c + 4], [a, c + 4, c]]
    last = 4 * (len(loops) - 1)
    tri += [[0, 2, 1], [0, 3, 2], [last, last + 1, last + 2], [last, last + 2, last + 3]]
    return v, np.array(tri), loops


def dihedral_probes(points, loops, half):
    """Points on the ideal's four corner lines away from the sharp joints and the ends."""
    t = np.diff(points, axis=0)
    seg_len = np.linalg.norm(t, axis=1)
    turn = np.zeros(len(points))
    for j in range(1, len(points) - 1):
        turn[j] = np.degrees(np.arccos(np.clip(t[j - 1].dot(t[j]) / (seg_len[j - 1] * seg_len[j]), -1, 1)))
    sharp = points[turn >= SHARP_TURN_DEGREES]
    r = half * np.sqrt(2)
    probes = []
    for j in range(len(loops) - 1):
        for k in range(4):
            a, b = loops[j][k], loops[j + 1][k]
            for s in np.linspace(0, 1, max(2, int(np.linalg.norm(b - a) / 0.05)))[1:-1]:
                p = a + s * (b - a)
                if len(sharp) and np.linalg.norm(sharp - p, axis=1).min() < r + half:
                    continue
                if min(np.linalg.norm(p - points[0]), np.linalg.norm(p - points[-1])) < r + 0.25:
                    continue
                probes.append(p)
    return np.array(probes)


def tiled_faces(v, f, ann, repetitions):
    """The template's faces laid along the curve without any cut: head + n slabs + tail."""
    x = v[f].mean(axis=1)[:, 0]
    rep = v[ann["repeat"]][:, 0]
    lo, hi = rep.min(), rep.max()
    return int((x < lo).sum() + (x > hi).sum() + repetitions * ((x >= lo) & (x <= hi)).sum())


def measure(name, v, f, pts, ideal, probes, rng, seconds, tiled, repetitions):
    from infermod import core
    q = core.mesh_quality(v, f)
    d12, d21 = surface_distances(v, f, ideal[0], ideal[1], rng, SAMPLES)
    dih = dihedrals(v, f, probes, PROBE_RADIUS)
    dev = np.abs(dih - 90.0)
    return {"solid": name, "seconds": seconds, "faces": int(len(f)), "tiled_faces": tiled, "repetitions": repetitions,
            "face_ratio": len(f) / tiled, "closed": bool(q["watertight"]), "boundary": q["boundary_edges"],
            "nonmanifold": q["nonmanifold_edges"], "hausdorff": float(max(d12.max(), d21.max())),
            "p99": float(max(np.percentile(d12, 99), np.percentile(d21, 99))), "mean": float(0.5 * (d12.mean() + d21.mean())),
            "probes": int(len(dih)), "dihedral_median": float(np.median(dih)), "dihedral_worst_dev": float(dev.max()),
            "within_5deg": float((dev <= 5.0).mean())}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--markdown", default=os.path.join(OUT, "generate_solids.md"))
    ap.add_argument("--stage", default=None, help="add-on staging folder holding infermod/ (default build/addon_stage)")
    args = ap.parse_args()
    core = core_from(args.stage)
    bpy = bpy_or_none()
    if bpy:
        from bench_generate import blender_array_curve
    os.makedirs(OUT, exist_ok=True)
    load = os.getloadavg()[0]
    v, f, ann = generate_templates.block()
    a = core.annotations_from_json(ann)
    half = 0.5
    rows = []
    for label, pts in CURVES.items():
        length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
        curve = label % length
        rng = np.random.default_rng(1)
        ideal_v, ideal_f, loops = ideal_sweep(pts, half)
        probes = dihedral_probes(pts, loops, half)
        for solid in ("samples", "faces"):
            t = time.perf_counter()
            r = core.generate(v, f, pts, a, params=core.GenerateParams(solid=solid))
            s = time.perf_counter() - t
            n = r.counts["repetitions"]
            row = measure(solid, r.vertices, r.faces, pts, (ideal_v, ideal_f), probes, rng, s, tiled_faces(v, f, ann, n), n)
            row["curve"] = curve
            row["solid_stage"] = r.seconds["solid"]
            rows.append(row)
            print(json.dumps(row))
        if bpy is not None:
            # Blender deforms about the object's origin: the section is centered on the curve as
            # infermod does (the template moved by -(0, 0.5, 0.5)).
            bv, bt, s = blender_array_curve(bpy, v - np.array([0, 0.5, 0.5], np.float32), f, pts)
            copies = int(round(len(bt) / len(f)))
            row = measure("Blender %s Array + Curve" % bpy.app.version_string, bv, bt, pts, (ideal_v, ideal_f), probes,
                          rng, s, copies * len(f), copies)
            row["curve"] = curve
            rows.append(row)
            print(json.dumps(row))
    lines = ["| curve | solid | wall s (solid stage) | faces (x template tiled) | closed | Hausdorff / p99 / mean to the ideal | "
             "dihedral at corners away from joints: median, worst deviation from 90, share within 5 deg (probes) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %.3f%s | %d (%.2fx of %d) | %s | %.3g / %.3g / %.3g | %.1f, %.1f, %.0f%% (%d) |" % (
            r["curve"], r["solid"], r["seconds"], " (%.3f)" % r["solid_stage"] if "solid_stage" in r else "", r["faces"], r["face_ratio"], r["tiled_faces"],
            "yes" if r["closed"] else "no (%d boundary, %d non-manifold edges)" % (r["boundary"], r["nonmanifold"]),
            r["hausdorff"], r["p99"], r["mean"], r["dihedral_median"], r["dihedral_worst_dev"], 100 * r["within_5deg"],
            r["probes"]))
    header = ("Machine: %s. Revision %s. Load average at the start: %.1f. Command: "
              "`.venv/bin/python bench/bench_generate_solids.py`. Template: the block of "
              "`blend_examples/generate_templates.py` (2 x 1 x 1, 1280 triangles, the middle unit repeatable), default "
              "parameters, one run each (wall time includes sampling and the Petri net for both solids). Ideal: the "
              "1 x 1 section swept along the same polyline, mitered (built in the script). Blender's copies are "
              "counted as its faces over the template's; its template is centered on the curve like infermod's.\n\n" % (
                  machine(), git_revision(), load))
    write_report(args.markdown, "generate_solids.json", header, lines, rows)


if __name__ == "__main__":
    sys.exit(main())
