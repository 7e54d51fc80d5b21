"""Template-analysis benchmark (issue 3): the full analysis of the Stanford bunny split per
stage, and the App. A sampler against Open3D's sample_points_poisson_disk on time and evenness
(coefficient of variation of the nearest-neighbor distance; lower is more even).

There is no peer for the analysis itself; the dissertation's setup stage took 16-68 s per data set.

Run: .venv/bin/python bench/bench_priors.py [--samples 500] [--delta-fraction 0.05]
     [--markdown bench/out/priors.md] [--stage DIR (an add-on stage to import instead of build/addon_stage)]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from common import OUT, REPO, best_of, git_revision, machine, open3d_or_none

BUNNY = os.path.normpath(os.path.join(REPO, "..", "shared", "data", "bunny", "bun_zipper.ply"))
STAGES = ["prepare", "sampling", "patches", "subsampling", "signatures", "features", "occlusion", "graph"]


def nn_cv(p):
    """Coefficient of variation of each point's nearest-neighbor distance (brute force)."""
    p = np.asarray(p, np.float64)
    d2 = ((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=2)
    np.fill_diagonal(d2, np.inf)
    d = np.sqrt(d2.min(axis=1))
    return float(d.std() / d.mean())


def surface_distance_max(o3d, v, f, p):
    """Largest distance from points p to the mesh (Open3D's raycasting scene), or None."""
    if o3d is None:
        return None
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(v), o3d.core.Tensor(f.astype(np.uint32)))
    return float(scene.compute_distance(o3d.core.Tensor(np.asarray(p, np.float32))).numpy().max())


def timed(fn, repeats):
    """(best wall seconds, CPU seconds of that run, result)."""
    best = (float("inf"), 0.0, None)
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        r = fn()
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        if wall < best[0]:
            best = (wall, cpu, r)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--samples", type=int, default=500)
    ap.add_argument("--delta-fraction", type=float, default=0.05)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--markdown", default=os.path.join(OUT, "priors.md"))
    ap.add_argument("--stage", default=None)
    args = ap.parse_args()
    if args.stage:
        sys.path.insert(0, args.stage)
    from infermod import core  # noqa: E402

    os.makedirs(OUT, exist_ok=True)
    o3d = open3d_or_none()
    v, f, _ = core.read_mesh(BUNNY)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))

    wall, cpu, pri = timed(lambda: core.analyze(v, f, samples=args.samples, delta_fraction=args.delta_fraction), args.repeats)
    t = pri.timings
    analysis = {"faces": int(len(f)), "samples": len(pri), "subsamples": int(len(pri.subsamples)),
                "edges": int(len(pri.edges)), "wall_s": wall, "cpu_s": cpu,
                "stages_s": {s: t[s] for s in STAGES}}

    rows = []
    w, c, (ours, _) = timed(lambda: core.sample_surface(v, f, args.samples, iterations=20, seed=1), args.repeats)
    rows.append({"method": "infermod sample_surface (area-weighted + 20 relaxation passes, App. A)", "s": w,
                 "cv": nn_cv(ours), "on_surface": surface_distance_max(o3d, v, f, ours)})
    w, c, (rand, _) = timed(lambda: core.sample_surface(v, f, args.samples, iterations=0, seed=1), args.repeats)
    rows.append({"method": "infermod area-weighted random (no relaxation)", "s": w, "cv": nn_cv(rand),
                 "on_surface": surface_distance_max(o3d, v, f, rand)})
    if o3d:
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v.astype(np.float64)),
                                         o3d.utility.Vector3iVector(f.astype(np.int32)))
        o3d.utility.random.seed(1)  # Open3D's samplers take their seed from this global generator
        w, c, pc = timed(lambda: mesh.sample_points_poisson_disk(args.samples), args.repeats)
        pts = np.asarray(pc.points)
        rows.append({"method": "Open3D %s sample_points_poisson_disk" % o3d.__version__, "s": w, "cv": nn_cv(pts),
                     "on_surface": surface_distance_max(o3d, v, f, pts)})
        w, c, pc = timed(lambda: mesh.sample_points_uniformly(args.samples), args.repeats)
        pts = np.asarray(pc.points)
        rows.append({"method": "Open3D %s sample_points_uniformly" % o3d.__version__, "s": w, "cv": nn_cv(pts),
                     "on_surface": surface_distance_max(o3d, v, f, pts)})

    lines = ["| stage | seconds |", "|---|---|"]
    for s in STAGES:
        lines.append("| %s | %.3f |" % (s, t[s]))
    lines.append("| **total (wall, best of %d)** | **%.3f** |" % (args.repeats, wall))
    lines.append("| total CPU time of that run (both threads) | %.3f |" % cpu)
    stage_table = "\n".join(lines)
    lines = ["| sampler (%d points on the bunny) | seconds | NN-distance CV | max distance to mesh / diagonal |" % args.samples,
             "|---|---|---|---|"]
    for r in rows:
        dist = "-" if r["on_surface"] is None else "%.1e" % (r["on_surface"] / diag)
        lines.append("| %s | %.4f | %.3f | %s |" % (r["method"], r["s"], r["cv"], dist))
    sampler_table = "\n".join(lines)
    header = ("Machine: %s. Revision %s. Command: `.venv/bin/python bench/bench_priors.py --samples %d --delta-fraction %g`. "
              "Stanford bunny (bun_zipper.ply, %d faces), %d priors, delta = %g x diagonal, %d sub-samples, %d graph "
              "edges. Stage times are those of the fastest of %d runs; wall clock, TBB on all cores.\n\n" % (
                  machine(), git_revision(), args.samples, args.delta_fraction, len(f), len(pri), args.delta_fraction,
                  len(pri.subsamples), len(pri.edges), args.repeats))
    text = header + stage_table + "\n\n" + sampler_table + "\n"
    with open(args.markdown, "w") as fh:
        fh.write(text)
    with open(os.path.join(OUT, "priors.json"), "w") as fh:
        json.dump({"analysis": analysis, "samplers": rows}, fh, indent=1)
    print(text)


if __name__ == "__main__":
    sys.exit(main())
