"""Sensor models against real frames (issue 18): the harness scanner's kinect, realsense and
laser models next to real depth frames, measured the same way on both.

    .venv/bin/python bench/bench_sensor_models.py [--out bench/out/sensor_models.json]

Real frames (read from ../shared/data, never copied): the two tabletop RGB-D frames (a
RealSense-class camera, fx 613 px, depth aligned to colour) and PCL's Kinect frame of the milk
carton scene. Harness frames: one view of a table top with three boxes and a can, 0.9 m away
at 45 degrees, under each sensor model. On every frame, as an organized depth image in the
camera frame:
- the table: the dominant plane (RANSAC, 1 cm) among points nearer than 1.5 m;
- noise against depth: a plane fitted to each 8x8 px tile of table pixels; the residual
  sigma along the normal, turned into an axial sigma by the ray's incidence; the same on
  32x32 px tiles, which keep the smooth part of the error (ripple, correlated noise);
- quantization: the smallest depth step between distinct values within a tile;
- flying pixels: among pixels whose neighbors 3 px to either side (in x or in y) lie on two
  depth layers more than 3 cm and 5% apart, the fraction lying between the layers (more
  than 15% of the gap from both);
- hole rate: pixels without a return inside the table's image bounding box (shrunk by 10%).
Plots go to docs/images/sensor_*.png; BENCHMARKS.md quotes the printed table.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
sys.path.insert(0, os.path.join(REPO, "build", "addon_stage"))

from infermod import core  # noqa: E402


def tabletop_frame(path):
    """(H, W, 3) camera-frame points of a back-projected tabletop PLY (x y z rgb u v), NaN elsewhere."""
    with open(path, "rb") as fh:
        header = b""
        while not header.endswith(b"end_header\n"):
            header += fh.readline()
        n = int([l for l in header.split(b"\n") if l.startswith(b"element vertex")][0].split()[2])
        dt = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"), ("b", "u1"), ("u", "<u2"), ("v", "<u2")])
        a = np.frombuffer(fh.read(n * dt.itemsize), dtype=dt)
    grid = np.full((480, 640, 3), np.nan, dtype=np.float64)
    grid[a["v"], a["u"]] = np.stack([a["x"], a["y"], a["z"]], axis=1)
    return grid


def pcd_frame(path):
    import open3d as o3d  # bench-only dependency (requirements-bench.txt)
    p = o3d.io.read_point_cloud(path, remove_nan_points=False, remove_infinite_points=False)
    return np.asarray(p.points).reshape(480, -1, 3).astype(np.float64)


def box(lo, hi):
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])], dtype=np.float32)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return v, np.array(f, dtype=np.int32)


def cylinder(r, h, x, y, n=48):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([x + r * np.cos(a), y + r * np.sin(a)], axis=1)
    v = np.vstack([np.c_[ring, np.zeros(n)], np.c_[ring, np.full(n, h)], [[x, y, 0], [x, y, h]]]).astype(np.float32)
    f = []
    for i in range(n):
        j = (i + 1) % n
        f += [(i, j, n + j), (i, n + j, n + i), (2 * n, j, i), (2 * n + 1, n + i, n + j)]
    return v, np.array(f, dtype=np.int32)


def harness_objects():
    """A 1.6 m x 1.2 m table top at z = 0 with boxes of YCB sizes and a can, in meters."""
    return [box((-0.8, -0.6, -0.04), (0.8, 0.6, 0.0)),
            box((-0.20, -0.05, 0), (-0.04, 0.01, 0.21)),    # cracker-box size
            box((0.05, 0.05, 0), (0.15, 0.10, 0.08)),       # gelatin-box size
            box((-0.05, -0.25, 0), (0.05, -0.19, 0.19)),    # mustard-bottle size as a box
            cylinder(0.034, 0.10, 0.15, -0.12)]             # soup-can size


def harness_frame(sensor, seed=1):
    """One view 0.9 m from the table center at 45 degrees, as camera-frame points (H, W, 3)."""
    d = 0.9
    eye = (0.0, -d * math.cos(math.radians(45)), d * math.sin(math.radians(45)))
    s = core.scan(harness_objects(), sensor=sensor, viewpoints=[eye], targets=[(0.0, 0.0, 0.0)], ground=False, seed=seed)
    im = s.images[0]
    p = im["positions"].reshape(-1, 3).astype(np.float64) - np.asarray(im["viewpoint"], dtype=np.float64)
    cam = p @ np.asarray(im["rotation"], dtype=np.float64)  # rows: R^T (p - eye)
    return cam.reshape(im["height"], im["width"], 3), s.hits / float(im["width"] * im["height"])


def table_plane(P, rng):
    """(unit normal, offset, inlier mask) of the dominant plane among points nearer than 1.5 m."""
    valid = np.isfinite(P[..., 2]) & (P[..., 2] < 1.5)
    pts = P[valid]
    sample = pts[rng.choice(len(pts), size=min(len(pts), 30000), replace=False)]
    best = (0, None)
    for _ in range(400):
        a, b, c = sample[rng.choice(len(sample), 3, replace=False)]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-9:
            continue
        n /= np.linalg.norm(n)
        count = int((np.abs(sample @ n - n @ a) < 0.01).sum())
        if count > best[0]:
            best = (count, (n, n @ a))
    n, off = best[1]
    close = np.abs(sample @ n - off) < 0.01
    c = sample[close].mean(axis=0)
    n = np.linalg.svd(sample[close] - c, full_matrices=False)[2][2]
    off = n @ c
    mask = np.zeros(P.shape[:2], dtype=bool)
    with np.errstate(invalid="ignore"):
        mask[valid] = np.abs(P[valid] @ n - off) < 0.015
    return n, off, mask


def tile_stats(P, mask, tile=8):
    """Per table tile: (mean z, axial sigma, smallest depth step)."""
    out = []
    H, W = mask.shape
    for y in range(0, H - tile + 1, tile):
        for x in range(0, W - tile + 1, tile):
            m = mask[y:y + tile, x:x + tile]
            if m.sum() < 0.9 * tile * tile:
                continue
            q = P[y:y + tile, x:x + tile][m]
            c = q.mean(axis=0)
            _, _, vt = np.linalg.svd(q - c, full_matrices=False)
            n = vt[2]
            sigma_n = float(np.std((q - c) @ n))
            cos = abs(n @ (c / np.linalg.norm(c)))
            z = np.unique(np.round(q[:, 2], 5))  # 0.01 mm: below any layer, above float noise
            step = float(np.min(np.diff(z))) if len(z) > 1 else float("nan")
            out.append((float(c[2]), sigma_n / max(cos, 0.2), step))
    return np.array(out)


def flying_fraction(Z, k=3, gap_abs=0.03, gap_rel=0.05, margin=0.15):
    flying = edges = 0
    for axis in (0, 1):
        a = np.roll(Z, k, axis=axis)
        b = np.roll(Z, -k, axis=axis)
        lo, hi = np.fmin(a, b), np.fmax(a, b)
        with np.errstate(invalid="ignore"):
            gap = hi - lo
            edge = np.isfinite(a) & np.isfinite(b) & np.isfinite(Z) & (gap > gap_abs) & (gap > gap_rel * lo)
            sl = [slice(k, -k), slice(None)] if axis == 0 else [slice(None), slice(k, -k)]
            edge[tuple(sl)] &= True
            inner = np.zeros_like(edge)
            inner[tuple(sl)] = edge[tuple(sl)]
            between = inner & (Z > lo + margin * gap) & (Z < hi - margin * gap)
        edges += int(inner.sum())
        flying += int(between.sum())
    return flying / max(edges, 1), edges


def hole_rate(P, mask):
    ys, xs = np.nonzero(mask)
    y0, y1 = np.percentile(ys, [5, 95]).astype(int)
    x0, x1 = np.percentile(xs, [5, 95]).astype(int)
    dy, dx = (y1 - y0) // 10, (x1 - x0) // 10
    region = P[y0 + dy:y1 - dy, x0 + dx:x1 - dx, 2]
    return float(np.isnan(region).mean())


def measure(name, P, rng, hit_fraction=None):
    n, off, mask = table_plane(P, rng)
    t = tile_stats(P, mask)
    big = tile_stats(P, mask, tile=32)  # sees the smooth part (ripple, correlation) that 8 px tiles fit away
    fly, edges = flying_fraction(P[..., 2])
    rec = {"frame": name, "pixels": int(P.shape[0] * P.shape[1]), "returns": int(np.isfinite(P[..., 2]).sum()),
           "table_pixels": int(mask.sum()), "tiles": int(len(t)), "flying_fraction": fly, "edge_pixels": edges,
           "hole_rate_table_box": hole_rate(P, mask)}
    bins = [(0.5, 0.7), (0.7, 0.9), (0.9, 1.1), (1.1, 1.4)]
    rec["sigma_by_depth"] = []
    for lo, hi in bins:
        sel = (t[:, 0] >= lo) & (t[:, 0] < hi) if len(t) else np.array([], dtype=bool)
        if sel.sum() >= 5:
            selb = (big[:, 0] >= lo) & (big[:, 0] < hi) if len(big) else np.array([], dtype=bool)
            rec["sigma_by_depth"].append({"z": [lo, hi], "tiles": int(sel.sum()), "median_sigma_mm": 1000 * float(np.median(t[sel, 1])),
                                          "median_sigma_32px_mm": 1000 * float(np.median(big[selb, 1])) if selb.sum() else float("nan"),
                                          "median_step_mm": 1000 * float(np.nanmedian(t[sel, 2]))})
    if hit_fraction is not None:
        rec["hits"] = hit_fraction
    rec["_tiles"] = t
    return rec


def plot(records, folder):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(folder, exist_ok=True)
    style = {"tabletop_000000 (real)": ("tab:blue", "o"), "tabletop_000002 (real)": ("tab:cyan", "o"),
             "pcl milk, Kinect (real)": ("tab:red", "o"), "harness kinect": ("tab:red", "x"),
             "harness realsense": ("tab:blue", "x"), "harness laser": ("tab:green", "x")}
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r in records:
        c, m = style[r["frame"]]
        t = r["_tiles"]
        if len(t):
            ax.scatter(t[:, 0], 1000 * t[:, 1], s=4, alpha=0.25, color=c, marker=m, label=r["frame"])
    z = np.linspace(0.45, 1.5, 100)
    ax.plot(z, 1000 * (0.0012 + 0.0019 * (z - 0.4) ** 2), "r-", lw=1.5, label="Nguyen 2012 (Kinect v1)")
    ax.plot(z, 1000 * z ** 2 * 0.08 / (447 * 0.05), "b-", lw=1.5, label="D435 RMS, f 447 px, b 50 mm")
    ax.plot(z, 1000 * z ** 2 * 0.08 / (613 * 0.055), "b--", lw=1, label="D415 RMS, f 613 px, b 55 mm")
    ax.set_xlabel("depth z (m)")
    ax.set_ylabel("axial sigma on 8x8 px table tiles (mm)")
    ax.set_ylim(0, 12)
    ax.legend(fontsize=7, markerscale=3)
    ax.set_title("Depth noise against depth: real frames and sensor models")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "sensor_sigma_vs_depth.png"), dpi=110)
    plt.close(fig)

    fig, axs = plt.subplots(1, 2, figsize=(8, 3.5))
    names = [r["frame"] for r in records]
    axs[0].barh(names, [100 * r["flying_fraction"] for r in records], color=[style[n][0] for n in names])
    axs[0].set_xlabel("flying pixels, % of depth-edge pixels")
    axs[1].barh(names, [100 * r["hole_rate_table_box"] for r in records], color=[style[n][0] for n in names])
    axs[1].set_xlabel("no return, % of the table's box")
    axs[1].set_yticklabels([])
    for a in axs:
        a.tick_params(axis="y", labelsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "sensor_edges_holes.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(REPO, "bench", "out", "sensor_models.json"))
    ap.add_argument("--images", default=os.path.join(REPO, "docs", "images"))
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    records = []
    for name, rel in [("tabletop_000000 (real)", "tabletop/tabletop_000000.ply"), ("tabletop_000002 (real)", "tabletop/tabletop_000002.ply"),
                      ("pcl milk, Kinect (real)", "pcl/milk_cartoon_all_small_clorox.pcd")]:
        path = os.path.join(SHARED, rel)
        if not os.path.exists(path):
            print("skip %s: ../shared/data/%s is absent" % (name, rel))
            continue
        P = tabletop_frame(path) if path.endswith(".ply") else pcd_frame(path)
        records.append(measure(name, P, rng))
    for sensor in ("kinect", "realsense", "laser"):
        P, hits = harness_frame(sensor)
        records.append(measure("harness " + sensor, P, rng, hits))
    print("| frame | returns / pixels | sigma, 8 px tiles, at 0.5-0.7 / 0.7-0.9 / 0.9-1.1 / 1.1-1.4 m (mm) | sigma, 32 px tiles (mm) "
          "| depth step at 0.9-1.1 m (mm) | flying (% of edge px) | no return in table box (%) |")
    print("|---|---|---|---|---|---|---|")
    for r in records:
        by = {tuple(b["z"]): b for b in r["sigma_by_depth"]}
        sig = " / ".join("%.2f" % by[b]["median_sigma_mm"] if b in by else "-" for b in [(0.5, 0.7), (0.7, 0.9), (0.9, 1.1), (1.1, 1.4)])
        big = " / ".join("%.2f" % by[b]["median_sigma_32px_mm"] if b in by else "-" for b in [(0.5, 0.7), (0.7, 0.9), (0.9, 1.1), (1.1, 1.4)])
        step = "%.2f" % by[(0.9, 1.1)]["median_step_mm"] if (0.9, 1.1) in by else "-"
        print("| %s | %d / %d | %s | %s | %s | %.1f | %.1f |" % (r["frame"], r["returns"], r["pixels"], sig, big, step,
                                                         100 * r["flying_fraction"], 100 * r["hole_rate_table_box"]))
    plot(records, args.images)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump([{k: v for k, v in r.items() if not k.startswith("_")} for r in records], fh, indent=1)
    print("wrote", args.out, "and", os.path.join(args.images, "sensor_*.png"))


if __name__ == "__main__":
    main()
