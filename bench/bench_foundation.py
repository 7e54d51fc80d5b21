"""Foundation benchmarks: file reading throughput, normal estimation and orientation,
voxel down-sampling and outlier removal, each against Open3D on the same data in the same run.

Run: .venv/bin/python bench/bench_foundation.py [--points 1000000] [--markdown bench/out/foundation.md]
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from common import OUT, best_of_with_cpu, git_revision, machine, open3d_or_none

from infermod import core  # noqa: E402  (path set up by common)


def timed(row, key, fn, repeats=3):
    """Runs fn (best of repeats); stores its wall seconds under row[key] and its process CPU
    seconds under row[key + "_cpu"]; returns fn's result."""
    row[key], row[key + "_cpu"], result = best_of_with_cpu(fn, repeats)
    return result


def surface_points(n, seed=0):
    """n points on a bumpy closed surface (a sphere with a low-frequency radial ripple) and
    small noise: curved, closed, and not trivially isotropic."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r = 1.0 + 0.15 * np.sin(3 * d[:, 0]) * np.cos(2 * d[:, 1])
    p = d * r[:, None] + rng.normal(scale=0.001, size=(n, 3))
    return p.astype(np.float32)


def o3d_cloud(o3d, p):
    pc = o3d.geometry.PointCloud()
    pc.points = o3d.utility.Vector3dVector(p.astype(np.float64))
    return pc


def bench_reading(o3d, p, rows, tmp):
    rng = np.random.default_rng(1)
    n = rng.normal(size=p.shape).astype(np.float32)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    c = rng.uniform(size=p.shape).astype(np.float32)
    for name in ["cloud.ply", "cloud.pcd"]:
        path = os.path.join(tmp, name)
        core.write_point_cloud(path, p, n, c)
        size = os.path.getsize(path)
        row = {}
        cloud = timed(row, "ours_s", lambda: core.read_point_cloud(path))
        assert len(cloud) == len(p)
        row.update(task="read %s (xyz+normal+rgb, %d points, %.0f MB, file in page cache)" % (cloud.format, len(p), size / 1e6),
                   ours_note="%.0f MB/s" % (size / 1e6 / row["ours_s"]))
        if o3d:
            pc = timed(row, "peer_s", lambda: o3d.io.read_point_cloud(path))
            assert len(pc.points) == len(p)
            row["peer_note"] = "%.0f MB/s" % (size / 1e6 / row["peer_s"])
        rows.append(row)


def bench_normals(o3d, p, rows, k=16):
    row = {"task": "PCA normals, k=%d, %d points (kd-tree build included)" % (k, len(p))}
    n = timed(row, "ours_s", lambda: core.estimate_normals(p, k=k, orient="none"))
    if o3d:
        def peer():
            pc = o3d_cloud(o3d, p)
            pc.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k))
            return pc
        timed(row, "peer_s", peer)
    rows.append(row)

    # Consistent orientation without a viewpoint: ours (MST propagation) vs Open3D's
    # orient_normals_consistent_tangent_plane (the same Hoppe method), and outward fraction.
    m = min(len(p), 200000)
    q, nq = p[:m], n[:m]
    row = {"task": "orient by propagation, k=%d, %d points" % (k, m)}
    oriented = timed(row, "ours_s", lambda: core.orient_normals_by_propagation(q, nq, k=k), repeats=1)
    row["ours_note"] = "%.2f%% outward" % (100 * np.mean(np.einsum("ij,ij->i", oriented, q) > 0))
    if o3d:
        def peer():
            pc = o3d_cloud(o3d, q)
            pc.normals = o3d.utility.Vector3dVector(nq.astype(np.float64))
            pc.orient_normals_consistent_tangent_plane(k)
            return pc
        pc = timed(row, "peer_s", peer, repeats=1)
        row["peer_note"] = "%.2f%% outward" % (100 * np.mean(np.einsum("ij,ij->i", np.asarray(pc.normals), q) > 0))
    rows.append(row)


def bench_cleanup(o3d, p, rows):
    voxel = 0.01
    row = {"task": "voxel down-sample %g, %d points" % (voxel, len(p))}
    q, _, _ = timed(row, "ours_s", lambda: core.voxel_downsample(p, voxel))
    row["ours_note"] = "%d points" % len(q)
    if o3d:
        pc = o3d_cloud(o3d, p)
        d = timed(row, "peer_s", lambda: pc.voxel_down_sample(voxel))
        row["peer_note"] = "%d points" % len(d.points)
    rows.append(row)

    row = {"task": "statistical outliers k=16, 2 sd, %d points" % len(p)}
    keep = timed(row, "ours_s", lambda: core.statistical_inliers(p, k=16, std_ratio=2.0))
    row["ours_note"] = "%d kept" % len(keep)
    if o3d:
        pc = o3d_cloud(o3d, p)
        _, idx = timed(row, "peer_s", lambda: pc.remove_statistical_outlier(16, 2.0))
        row["peer_note"] = "%d kept" % len(idx)
    rows.append(row)


def markdown(rows, o3d):
    peer = "Open3D %s" % o3d.__version__ if o3d else "no peer installed"
    lines = ["| task | infermod wall s (CPU s) | %s wall s (CPU s) | peer / infermod (wall) | infermod | peer |" % peer,
             "|---|---|---|---|---|---|"]
    for r in rows:
        ours = "%.3f (%.2f)" % (r["ours_s"], r["ours_s_cpu"])
        peer_t = "%.3f (%.2f)" % (r["peer_s"], r["peer_s_cpu"]) if "peer_s" in r else "-"
        ratio = "%.1fx" % (r["peer_s"] / r["ours_s"]) if "peer_s" in r else "-"
        lines.append("| %s | %s | %s | %s | %s | %s |" % (r["task"], ours, peer_t, ratio, r.get("ours_note", ""), r.get("peer_note", "")))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--markdown", default=os.path.join(OUT, "foundation.md"))
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    o3d = open3d_or_none()
    p = surface_points(args.points)
    rows = []
    bench_reading(o3d, p, rows, OUT)
    bench_normals(o3d, p, rows)
    bench_cleanup(o3d, p, rows)
    table = markdown(rows, o3d)
    header = "Machine: %s. Revision %s. Command: `.venv/bin/python bench/bench_foundation.py --points %d`. Times are the best of 3 runs (orientation: 1 run); wall clock, with the process CPU seconds (all threads) of that run in brackets; both libraries free to use both cores. Load average at the start: %.1f.\n\n" % (
        machine(), git_revision(), args.points, os.getloadavg()[0])
    with open(args.markdown, "w") as f:
        f.write(header + table + "\n")
    with open(os.path.join(OUT, "foundation.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print(header + table)


if __name__ == "__main__":
    sys.exit(main())
