"""infermod reconstruct at the full harness sizes (scene 1 of the full suite: 24 YCB objects,
174k points; the same pile scanned to about 50k points, the issue's speed target; scene 6: 60
objects, 641k points), end to end with solids, peak memory from /usr/bin/time, and Open3D's
FPFH+RANSAC+ICP on the same clouds in the same run. Writes bench/out/reconstruct_sizes.md.

    .venv/bin/python bench/bench_reconstruct_sizes.py
"""
import json
import os
import re
import subprocess
import time

from common import OUT, REPO, git_revision, machine, open3d_or_none
from run_benchmarks import peer_recognition, write_result

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
YCB = ["CrackerBox", "MustardBottle", "PowerDrill", "TomatoSoupCan", "PottedMeatCan", "Banana", "MasterChefCan", "GelatinBox"]
# (name, file stem, objects, views, rays per side). The middle case is the speed
# target size: about 50k points and 24 objects (the same pile as the first, scanned coarser).
CASES = [("24 objects", "24", 24, 5, 260), ("24 objects, 50k points", "24s", 24, 5, 140), ("60 objects", "60", 60, 6, 450)]


def main():
    exe = os.path.join(REPO, "build", "native", "infermod")
    work = os.path.join(OUT, "sizes")
    os.makedirs(work, exist_ok=True)
    templates = sum([["--template", "%s=%s" % (n, os.path.join(SHARED, "ycb", "Ycb%s.obj" % n))] for n in YCB], [])
    cache = os.path.join(work, "priors.bin")
    rows, peers = [], []
    o3d = open3d_or_none()
    for name, stem, count, views, res in CASES:
        scene, cloud, out = (os.path.join(work, "%s.%s" % (stem, e)) for e in ("json", "ply", "out"))
        subprocess.run([exe, "pile", *templates, "--count", str(count), "--seed", "1", "--out", scene], check=True, capture_output=True)
        subprocess.run([exe, "scan", scene, "--out", cloud, "--views", str(views), "--resolution", str(res), "--normals",
                        "estimated", "--seed", "1"], check=True, capture_output=True)
        t = time.perf_counter()
        r = subprocess.run(["/usr/bin/time", "-v", exe, "reconstruct", cloud, *templates, "--out", out, "--priors-cache", cache],
                           capture_output=True, text=True, check=True)
        secs = time.perf_counter() - t
        peak = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1)) / 1024
        res_json = json.load(open(os.path.join(out, "RESULT.json")))
        ev_path = os.path.join(out, "eval.json")
        subprocess.run([exe, "eval", "--truth", scene, "--result", os.path.join(out, "RESULT.json"), "--json", ev_path],
                       check=True, capture_output=True)
        ev = json.load(open(ev_path))
        points = int(re.search(r"read +(\d+) points", r.stdout).group(1))
        rows.append((name, points, secs, peak, res_json["timings_s"], ev))
        print(name, points, "%.1f s" % secs, "F1 %.2f" % ev["f1"], flush=True)
        if o3d:
            # The harness's peer, same settings, on the same cloud in the same run.
            found, psecs = peer_recognition(o3d, cloud, {n: os.path.join(SHARED, "ycb", "Ycb%s.obj" % n) for n in YCB}, 0.006)
            rp = os.path.join(work, "%s_open3d.json" % stem)
            write_result(rp, "Open3D FPFH+RANSAC+ICP", found, psecs)
            pev_path = os.path.join(work, "%s_open3d_eval.json" % stem)
            subprocess.run([exe, "eval", "--truth", scene, "--result", rp, "--json", pev_path], check=True, capture_output=True)
            peers.append((name, psecs, json.load(open(pev_path)), secs, ev))
            print(name, "Open3D %.1f s" % psecs, flush=True)
    L = ["# Reconstruct at the full harness sizes", "",
         "Machine: %s  " % machine(), "Revision: %s; command: `.venv/bin/python bench/bench_reconstruct_sizes.py`." % git_revision(), "",
         "The full suite's scene 1 and scene 6 (`infermod pile --seed 1`, `infermod scan --seed 1`: 5 views at 260x260 rays "
         "and 6 views at 450x450), and scene 1's pile scanned with 5 views at 140x140 rays (about 50k points: the issue's "
         "target is under 5 s end to end at that size), end to end with solids; the analysis column is the 8 templates' analysis, "
         "from scratch when bench/out/sizes/priors.bin was absent and loaded from it otherwise. Competition is the "
         "rival search at each candidate, sweep the point-pair search of leftover clusters (docs/reconstruct.md).", "",
         "| scene | points | wall s | peak MB | analysis s | calibration s | search s | structure s | competition s | sweep s | solids s | correct | found | F1 | wrong template | missed | duplicates |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, points, secs, peak, t, ev in rows:
        L.append("| %s | %d | %.1f | %.0f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d/%d | %d | %.2f | %d | %d | %d |" % (
            name, points, secs, peak, t["analysis"], t["calibration"], t["search"], t["structure"], t.get("challenge", 0.0),
            t.get("sweep", 0.0), t["solids"], ev["correct"],
            ev["true_objects"], ev["found_objects"], ev["f1"], ev["errors"]["wrong_template"], ev["errors"]["missed"], ev["duplicates"]))
    if peers:
        L += ["", "Open3D FPFH+RANSAC+ICP (the harness's peer and settings) on the same clouds in this run; infermod's seconds "
              "are its whole run above (with solids), Open3D's its recognition alone.", "",
              "| scene | method | seconds | correct | found | F1 | wrong template | missed | time ratio infermod / Open3D |",
              "|---|---|---|---|---|---|---|---|---|"]
        for name, psecs, pev, secs, ev in peers:
            for method, t, e in (("Open3D FPFH+RANSAC+ICP", psecs, pev), ("infermod", secs, ev)):
                L.append("| %s | %s | %.1f | %d/%d | %d | %.2f | %d | %d | %s |" % (
                    name, method, t, e["correct"], e["true_objects"], e["found_objects"], e["f1"], e["errors"]["wrong_template"],
                    e["errors"]["missed"], "%.2f" % (secs / psecs) if method == "infermod" else ""))
    open(os.path.join(OUT, "reconstruct_sizes.md"), "w").write("\n".join(L) + "\n")
    print("\n".join(L))


if __name__ == "__main__":
    main()
