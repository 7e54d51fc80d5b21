"""Surface benchmarks (issue 4): MLS projection throughput and samples -> closed mesh, against
Open3D's screened Poisson reconstruction on the same oriented samples in the same run, with the
watertightness of each output.

Run: .venv/bin/python bench/bench_surface.py [--sizes 100000 1000000] [--markdown bench/out/surface.md]
     [--stage DIR]  (an add-on staging folder to import infermod from, instead of build/addon_stage)
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from common import OUT, best_of_with_cpu, git_revision, machine, open3d_or_none


def bumpy_samples(n, noise=0.001, seed=0):
    """n oriented samples of a closed bumpy surface r(d) = 1 + 0.15 sin(3x) cos(2y) over unit
    directions d (the same shape as bench_foundation), with normals from the gradient of
    F(p) = |p| - r(p / |p|) and Gaussian position noise."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    p = d * radius(d)[:, None]

    def F(q):
        u = q / np.linalg.norm(q, axis=1, keepdims=True)
        return np.linalg.norm(q, axis=1) - radius(u)

    eps = 1e-5
    g = np.stack([(F(p + eps * e) - F(p - eps * e)) / (2 * eps) for e in np.eye(3)], axis=1)
    g /= np.linalg.norm(g, axis=1, keepdims=True)
    p = p + rng.normal(scale=noise, size=p.shape)
    return p.astype(np.float32), g.astype(np.float32)


def radius(d):
    return 1.0 + 0.15 * np.sin(3 * d[:, 0]) * np.cos(2 * d[:, 1])


def surface_error(v):
    """Mean |r(v/|v|) - |v|| over the vertices: the radial distance to the exact surface."""
    u = v / np.linalg.norm(v, axis=1, keepdims=True)
    return float(np.mean(np.abs(np.linalg.norm(v, axis=1) - radius(u))))


def closed_manifold(faces):
    """True when every edge lies in exactly two faces and neighbors wind consistently."""
    f = np.asarray(faces, dtype=np.int64)
    if len(f) == 0:
        return False
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    n = int(e.max()) + 1
    _, undirected = np.unique(np.sort(e, axis=1) @ np.array([n, 1]), return_counts=True)
    _, directed = np.unique(e @ np.array([n, 1]), return_counts=True)
    return bool((undirected == 2).all() and (directed == 1).all())


def bench_size(core, o3d, n, rows):
    p, nrm = bumpy_samples(n)
    repeats = 3 if n <= 200_000 else 1
    t_proj, c_proj, _ = best_of_with_cpu(lambda: core.mls_project(p, nrm), repeats)
    rows.append({"task": "MLS projection, %d samples" % n, "ours_s": t_proj, "ours_s_cpu": c_proj,
                 "ours_quality": "%.2f M points/s" % (n / t_proj / 1e6)})

    t_mesh, c_mesh, m = best_of_with_cpu(lambda: core.mesh_from_samples(p, nrm), repeats)
    stages = ", ".join("%s %.3f" % (k, m.seconds[k]) for k in ("projection", "grid", "meshing", "cleanup"))
    row = {"task": "samples -> closed mesh, %d samples" % n, "ours_s": t_mesh, "ours_s_cpu": c_mesh,
           "ours_quality": "%d faces, %s, mean error %.5f; stages (s): %s" % (
               len(m.faces), "closed+manifold" if closed_manifold(m.faces) else "NOT closed", surface_error(m.vertices), stages)}
    if o3d:
        depth = 8 if n <= 200_000 else 9

        def poisson():
            pc = o3d.geometry.PointCloud()
            pc.points = o3d.utility.Vector3dVector(p.astype(np.float64))
            pc.normals = o3d.utility.Vector3dVector(nrm.astype(np.float64))
            mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pc, depth=depth)
            return mesh

        row["peer_s"], row["peer_s_cpu"], mesh = best_of_with_cpu(poisson, repeats)
        pf = np.asarray(mesh.triangles)
        row["peer_quality"] = "Poisson depth %d: %d faces, %s, mean error %.5f" % (
            depth, len(pf), "closed+manifold" if closed_manifold(pf) else "NOT closed", surface_error(np.asarray(mesh.vertices)))
    rows.append(row)


def markdown(rows, o3d):
    peer = "Open3D %s Poisson" % o3d.__version__ if o3d else "no peer installed"
    lines = ["| task | infermod wall s (CPU s) | %s wall s (CPU s) | peer / infermod (wall) | infermod | peer |" % peer,
             "|---|---|---|---|---|---|"]
    for r in rows:
        ratio = "%.1fx" % (r["peer_s"] / r["ours_s"]) if "peer_s" in r else "-"
        lines.append("| %s | %.3f (%.2f) | %s | %s | %s | %s |" % (
            r["task"], r["ours_s"], r["ours_s_cpu"], "%.3f (%.2f)" % (r["peer_s"], r["peer_s_cpu"]) if "peer_s" in r else "-", ratio,
            r.get("ours_quality", ""), r.get("peer_quality", "")))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    ap.add_argument("--markdown", default=os.path.join(OUT, "surface.md"))
    ap.add_argument("--stage", default=None, help="add-on staging folder holding infermod/ (default build/addon_stage)")
    args = ap.parse_args()
    if args.stage:
        sys.path.insert(0, os.path.abspath(args.stage))
    from infermod import core  # noqa: E402  (path set up by common or --stage)

    os.makedirs(OUT, exist_ok=True)
    o3d = open3d_or_none()
    load = os.getloadavg()[0]
    rows = []
    for n in args.sizes:
        bench_size(core, o3d, n, rows)
    table = markdown(rows, o3d)
    header = ("Machine: %s. Revision %s. Command: `.venv/bin/python bench/bench_surface.py --sizes %s`. Samples: a closed "
              "bumpy sphere (radius 0.85-1.15) with exact normals and 0.1%% position noise. Times are the best of 3 runs "
              "(1M: 1 run), wall clock with the process CPU seconds (all threads) of that run in brackets, both libraries "
              "using both cores (load average at the start: %.1f); mean error is the mean radial distance of the "
              "output vertices to the exact surface. PCL's MLS is not installed here (no Debian or PyPI package in use), "
              "so it is not compared.\n\n" % (machine(), git_revision(), " ".join(map(str, args.sizes)), load))
    with open(args.markdown, "w") as f:
        f.write(header + table + "\n")
    with open(os.path.join(OUT, "surface.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print(header + table)


if __name__ == "__main__":
    sys.exit(main())
