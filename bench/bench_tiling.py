"""Tiling at scale (issue 19, "Beyond one machine"; docs/tiling.md): a YCB scene (60 objects by default) spread
over a wide floor (`infermod pile --spread S --seed 1`), scanned from 24 views, reconstructed
whole and as 8 tiles (`infermod tile --tiles 8`, the jobs run by `xargs -P`, `infermod merge`),
both with a warm prior cache. Reports the objects both found, the largest corner distance
between matched poses (symmetric poses are one pose), F1 of each against the truth, times and
peak memory. Writes bench/out/tiling.md.

    .venv/bin/python bench/bench_tiling.py [--count 60] [--resolution 640] [--spread 4] [--jobs 2]
"""
import argparse
import json
import os
import re
import subprocess

import numpy as np

from bench_scale import EXE, templates, timed
from common import OUT, git_revision, machine

WORK = os.path.join(OUT, "tiling")


def template_vertices(result_path):
    """Per template name, its mesh vertices, read through the CLI-independent OBJ reader."""
    out = {}
    r = json.load(open(result_path))
    for t in r["templates"]:
        path = t["path"] if os.path.isabs(t["path"]) else os.path.join(os.path.dirname(result_path), t["path"])
        v = [list(map(float, line.split()[1:4])) for line in open(path) if line.startswith("v ")]
        out[t["name"]] = np.array(v)
    return out


def largest_pose_distance(a, b, verts):
    """Objects of a matched to b by template and nearest center: (matched, unmatched, worst
    distance of a vertex of one posed template to the same vertex of the other, over pairs whose
    rotations agree, and how many pairs had a symmetric rotation instead)."""
    def posed(o):
        m = np.array(o["pose"]).reshape(4, 4)
        return verts[o["template"]] @ m[:3, :3].T + m[:3, 3]
    used, worst, symmetric, matched = set(), 0.0, 0, 0
    for o in a:
        pa = posed(o)
        best = None
        for j, p in enumerate(b):
            if j in used or p["template"] != o["template"]:
                continue
            d = np.linalg.norm(pa.mean(0) - posed(p).mean(0))
            if best is None or d < best[0]:
                best = (d, j)
        if best is None or best[0] > 0.1 * np.linalg.norm(np.ptp(pa, axis=0)):
            continue
        used.add(best[1])
        matched += 1
        d = np.abs(pa - posed(b[best[1]])).max()
        if d > 1e-2:
            symmetric += 1
        else:
            worst = max(worst, d)
    return matched, len(a) - matched, worst, symmetric


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=int, default=640)
    ap.add_argument("--spread", type=float, default=4.0)
    ap.add_argument("--jobs", type=int, default=2, help="tile jobs at once (xargs -P)")
    ap.add_argument("--count", type=int, default=60, help="objects in the scene")
    args = ap.parse_args()
    os.makedirs(WORK, exist_ok=True)
    stem = "site%d_%g" % (args.count, args.spread)
    scene, cloud = os.path.join(WORK, stem + ".json"), os.path.join(WORK, "%s_%d.ply" % (stem, args.resolution))
    if not os.path.exists(scene):
        subprocess.run([EXE, "pile", *templates(), "--count", str(args.count), "--spread", str(args.spread), "--seed", "1", "--out", scene],
                       check=True, capture_output=True)
    if not os.path.exists(cloud):
        subprocess.run([EXE, "scan", scene, "--out", cloud, "--views", "24", "--resolution", str(args.resolution), "--seed", "1"],
                       check=True, capture_output=True)
    cache = os.path.join(OUT, "scale", "priors.bin")  # the same templates and options as bench_scale.py
    os.makedirs(os.path.dirname(cache), exist_ok=True)
    whole = os.path.join(WORK, "%s_%d_whole" % (stem, args.resolution))
    cmd = [EXE, "reconstruct", cloud, *templates(), "--out", whole, "--priors-cache", cache]
    w_wall, w_cpu, w_peak, out = timed(cmd)
    points = int(re.search(r"read +(\d+) points", out).group(1))
    print("whole: %d points, %.1f s, %.0f MB" % (points, w_wall, w_peak), flush=True)

    tiles = os.path.join(WORK, "%s_%d_tiles" % (stem, args.resolution))
    t_wall, _, t_peak, tile_out = timed([EXE, "tile", cloud, *templates(), "--tiles", "8", "--out", tiles])
    manifest = json.load(open(os.path.join(tiles, "TILES.json")))
    written = sum(t["points"] for t in manifest["tiles"])
    clouds = [os.path.join(tiles, t["cloud"]) for t in manifest["tiles"]]
    job = " ".join(["'%s'" % a for a in [EXE, "reconstruct", "{}", *templates(), "--out", "{}.out", "--priors-cache", cache]])
    j_wall, j_cpu, j_peak, _ = timed(["sh", "-c", "printf '%%s\\n' %s | xargs -P %d -I{} %s > /dev/null" % (
        " ".join(clouds), args.jobs, job)])
    tile_secs = [json.load(open(c + ".out/RESULT.json"))["seconds"] for c in clouds]
    merged = os.path.join(WORK, "%s_%d_merged" % (stem, args.resolution))
    m_wall, _, _, merge_out = timed([EXE, "merge", os.path.join(tiles, "TILES.json"), *[c + ".out/RESULT.json" for c in clouds],
                                     "--out", merged])
    a = json.load(open(os.path.join(whole, "RESULT.json")))["objects"]
    mres = json.load(open(os.path.join(merged, "RESULT.json")))
    b = mres["objects"]
    matched, unmatched, worst, symmetric = largest_pose_distance(a, b, template_vertices(os.path.join(whole, "RESULT.json")))
    f1 = []
    for r in (whole, merged):
        subprocess.run([EXE, "eval", "--truth", scene, "--result", os.path.join(r, "RESULT.json"), "--json", r + ".eval.json"],
                       check=True, capture_output=True)
        f1.append(json.load(open(r + ".eval.json"))["f1"])
    L = ["# Tiling", "", "Machine: %s  " % machine(),
         "Revision: %s; command: `.venv/bin/python bench/bench_tiling.py --count %d --resolution %d --spread %g --jobs %d`; load %.1f at the end." % (
             git_revision(), args.count, args.resolution, args.spread, args.jobs, os.getloadavg()[0]), "",
         "| run | points | wall s | CPU s | peak MB | objects | F1 |", "|---|---|---|---|---|---|---|",
         "| whole | %d | %.1f | %.1f | %.0f | %d | %.2f |" % (points, w_wall, w_cpu, w_peak, len(a), f1[0]),
         "| tile (8 tiles, overlap %.3f) | %d written (%.2f per point) | %.1f | | %.0f | | |" % (
             manifest["overlap"], written, written / points, t_wall, t_peak),
         "| 8 jobs, xargs -P %d | | %.1f | %.1f | %.0f (largest job) | | |" % (args.jobs, j_wall, j_cpu, j_peak),
         "| slowest job alone | | %.1f | | | | |" % max(tile_secs),
         "| merge | | %.1f | | | %d (dropped %d outside the core, %d duplicates) | %.2f |" % (
             m_wall, len(b), mres["outside_core"], mres["duplicates"], f1[1]), "",
         "Matched %d of the whole run's %d objects in the merged result (%d unmatched); largest vertex distance between "
         "matched poses %.3g (cloud units), over the %d pairs whose rotations agree; %d pairs took a symmetric rotation." % (
             matched, len(a), unmatched, worst, matched - symmetric, symmetric)]
    with open(os.path.join(OUT, "tiling.md"), "w") as fh:
        fh.write("\n".join(L) + "\n")
    print("\n".join(L))


if __name__ == "__main__":
    main()
