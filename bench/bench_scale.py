"""infermod reconstruct against the number of points (issue 19, "Scale"): one 60-object YCB heap
(`infermod pile --seed 1`) scanned from 24 views at three ray counts (about 1M, 2M and 5M
points), each run end to end with solids and a warm prior cache; wall and CPU seconds and peak
RSS from /usr/bin/time, the stages from RESULT.json. Writes bench/out/scale.md and
bench/out/scale.png (time and memory against points). The machine's load is recorded beside the
numbers: wall time on a shared machine mostly measures the others' work, CPU time does not.

    .venv/bin/python bench/bench_scale.py [--sizes 280,400,640]
"""
import argparse
import json
import os
import re
import subprocess

from common import OUT, REPO, git_revision, machine

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
YCB = ["CrackerBox", "MustardBottle", "PowerDrill", "TomatoSoupCan", "PottedMeatCan", "Banana", "MasterChefCan", "GelatinBox"]
EXE = os.path.join(REPO, "build", "native", "infermod")
WORK = os.path.join(OUT, "scale")


def templates():
    return sum([["--template", "%s=%s" % (n, os.path.join(SHARED, "ycb", "Ycb%s.obj" % n))] for n in YCB], [])


def scene_and_cloud(res, views=24):
    """The 60-object heap and its scan at res x res rays per view (made once, reused)."""
    scene, cloud = os.path.join(WORK, "heap60.json"), os.path.join(WORK, "heap60_%d.ply" % res)
    if not os.path.exists(scene):
        subprocess.run([EXE, "pile", *templates(), "--count", "60", "--seed", "1", "--out", scene], check=True, capture_output=True)
    if not os.path.exists(cloud):
        subprocess.run([EXE, "scan", scene, "--out", cloud, "--views", str(views), "--resolution", str(res), "--seed", "1"],
                       check=True, capture_output=True)
    return scene, cloud


def timed(args):
    """Runs args under /usr/bin/time -v: (wall s, cpu s, peak MB, stdout)."""
    r = subprocess.run(["/usr/bin/time", "-v", *args], capture_output=True, text=True, check=True)
    field = lambda name: re.search(name + r": ([\d.:]+)", r.stderr).group(1)  # noqa: E731
    wall = sum(float(x) * 60 ** i for i, x in enumerate(reversed(field(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\)").split(":"))))
    cpu = float(field("User time \\(seconds\\)")) + float(field("System time \\(seconds\\)"))
    return wall, cpu, int(field(r"Maximum resident set size \(kbytes\)")) / 1024, r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="280,400,640", help="rays per view side of the scans")
    args = ap.parse_args()
    os.makedirs(WORK, exist_ok=True)
    cache = os.path.join(WORK, "priors.bin")
    rows = []
    for res in [int(s) for s in args.sizes.split(",")]:
        scene, cloud = scene_and_cloud(res)
        out = os.path.join(WORK, "heap60_%d.out" % res)
        load = os.getloadavg()[0]
        cmd = [EXE, "reconstruct", cloud, *templates(), "--out", out, "--priors-cache", cache]
        if not os.path.exists(cache):
            subprocess.run(cmd, check=True, capture_output=True)  # the first run analyzes; it is not the one measured
        wall, cpu, peak, stdout = timed(cmd)
        points = int(re.search(r"read +(\d+) points", stdout).group(1))
        t = json.load(open(os.path.join(out, "RESULT.json")))["timings_s"]
        subprocess.run([EXE, "eval", "--truth", scene, "--result", os.path.join(out, "RESULT.json"), "--json", out + ".eval.json"],
                       check=True, capture_output=True)
        f1 = json.load(open(out + ".eval.json"))["f1"]
        rows.append(dict(res=res, points=points, wall=wall, cpu=cpu, peak=peak, load=load, f1=f1, t=t))
        print("%d points: %.1f s wall, %.1f s CPU, %.0f MB, F1 %.2f (load %.1f)" % (points, wall, cpu, peak, f1, load), flush=True)

    L = ["# Reconstruct against points", "", "Machine: %s  " % machine(),
         "Revision: %s; command: `.venv/bin/python bench/bench_scale.py --sizes %s`." % (git_revision(), args.sizes), "",
         "| rays per view | points | wall s | CPU s | peak MB | MB per 1M points | load (1 min) | prepare s | search s | structure s | competition s | sweep s | solids s | F1 |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = r["t"]
        L.append("| 24 x %d^2 | %d | %.1f | %.1f | %.0f | %.0f | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |" % (
            r["res"], r["points"], r["wall"], r["cpu"], r["peak"], r["peak"] / (r["points"] / 1e6), r["load"], t["prepare"],
            t["search"], t["structure"], t["challenge"], t["sweep"], t["solids"], r["f1"]))
    with open(os.path.join(OUT, "scale.md"), "w") as fh:
        fh.write("\n".join(L) + "\n")
    print("\n".join(L))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    mp = [r["points"] / 1e6 for r in rows]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.5))
    a1.plot(mp, [r["wall"] for r in rows], "o-", label="wall")
    a1.plot(mp, [r["cpu"] for r in rows], "s-", label="CPU (all threads)")
    a1.set_xlabel("points (millions)"), a1.set_ylabel("seconds"), a1.legend(), a1.grid(alpha=0.3)
    a2.plot(mp, [r["peak"] for r in rows], "o-")
    a2.set_xlabel("points (millions)"), a2.set_ylabel("peak RSS (MB)"), a2.grid(alpha=0.3)
    a1.set_ylim(bottom=0), a2.set_ylim(bottom=0), a1.set_xlim(left=0), a2.set_xlim(left=0)
    fig.suptitle("infermod reconstruct, 60-object heap, warm prior cache")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "scale.png"), dpi=110)


if __name__ == "__main__":
    main()
