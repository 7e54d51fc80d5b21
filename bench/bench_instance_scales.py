"""Instances at other scales than their templates (issue 18, the dissertation's Example 13): heaps
of 12 objects of the example templates (box, notched box, can) piled with
`infermod pile --scale-range 0.8,1.25`, scanned from 5 views at 240 rays per side, reconstructed
without solids under each configuration below, and scored by `infermod eval` (ADD over each
template's symmetries below 10% of the diameter; a find at the wrong scale is wrong).

Configurations: the defaults (scale 1 only); `structure.estimate_scale` alone (the object's ICP
fits a similarity); the scales listed as Example 13 does (`--scales 0.8,1,1.25`) with and without
it.

Run: .venv/bin/python bench/bench_instance_scales.py [--seeds 5 6 7] [--markdown bench/out/instance_scales.md]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from common import OUT, REPO, git_revision, machine, write_report

CONFIGS = [
    ("defaults (scale 1)", []),
    ("estimate_scale", ["--set", "structure.estimate_scale=true"]),
    ("scales 0.8,1,1.25", ["--scales", "0.8,1,1.25"]),
    ("scales 0.8,1,1.25 + estimate_scale", ["--scales", "0.8,1,1.25", "--set", "structure.estimate_scale=true"]),
]


def run(cmd, log):
    with open(log, "w") as fh:
        subprocess.run(cmd, check=True, stdout=fh, stderr=subprocess.STDOUT, cwd=REPO)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--infermod", default=os.path.join(REPO, "build", "native", "infermod"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[5, 6, 7])
    ap.add_argument("--markdown", default=os.path.join(OUT, "instance_scales.md"))
    args = ap.parse_args()
    work = os.path.join(OUT, "instance_scales")
    tdir = os.path.join(work, "templates")
    os.makedirs(work, exist_ok=True)
    run([sys.executable, "blend_examples/make_example_templates.py", tdir], os.path.join(work, "templates.log"))
    templates = sum([["--template", "%s=%s" % (n, os.path.join(tdir, n + ".obj"))] for n in ("box", "notched_box", "can")], [])
    load, rows = os.getloadavg()[0], []
    for seed in args.seeds:
        folder = os.path.join(work, "seed%d" % seed)
        os.makedirs(folder, exist_ok=True)
        truth, cloud = os.path.join(folder, "scene.json"), os.path.join(folder, "cloud.ply")
        run([args.infermod, "pile"] + templates + ["--count", "12", "--seed", str(seed), "--scale-range", "0.8,1.25",
                                                    "--out", truth], os.path.join(folder, "pile.log"))
        run([args.infermod, "scan", truth, "--out", cloud, "--views", "5", "--resolution", "240", "--normals", "estimated"],
            os.path.join(folder, "scan.log"))
        for k, (name, extra) in enumerate(CONFIGS):
            out = os.path.join(folder, "config%d" % k)
            t0 = time.perf_counter()
            run([args.infermod, "reconstruct", cloud, "--out", out, "--no-solids"] + templates + extra, out + ".log")
            seconds = time.perf_counter() - t0
            ev = os.path.join(out, "eval.json")
            run([args.infermod, "eval", "--truth", truth, "--result", os.path.join(out, "RESULT.json"), "--json", ev,
                 "--no-self-intersections"], out + "_eval.log")
            e = json.load(open(ev))
            rows.append({"seed": seed, "config": name, "seconds": seconds, "found": e["found_objects"], "correct": e["correct"],
                         "f1": e["f1"], "wrong_template": e["errors"]["wrong_template"],
                         "wrong_orientation": e["errors"]["wrong_orientation"], "missed": e["errors"]["missed"],
                         "duplicates": e["duplicates"], "spurious": e["spurious"]})
            print(json.dumps(rows[-1]), flush=True)
    lines = ["| configuration | seed | found | correct of 12 | F1 | wrong template / orientation / missed | duplicates | seconds |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %d | %d | %d | %.2f | %d / %d / %d | %d | %.1f |" % (
            r["config"], r["seed"], r["found"], r["correct"], r["f1"], r["wrong_template"], r["wrong_orientation"],
            r["missed"], r["duplicates"], r["seconds"]))
    lines += ["", "| configuration | mean F1 over the seeds | correct in all |", "|---|---|---|"]
    for name, _ in CONFIGS:
        mine = [r for r in rows if r["config"] == name]
        lines.append("| %s | %.2f | %d of %d |" % (name, sum(r["f1"] for r in mine) / len(mine), sum(r["correct"] for r in mine),
                                                   12 * len(mine)))
    header = ("Machine: %s. Revision %s. Load average at the start: %.1f. Command: `.venv/bin/python "
              "bench/bench_instance_scales.py --seeds %s` (finished %s).\n\n" % (
                  machine(), git_revision(), load, " ".join(map(str, args.seeds)),
                  time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())))
    write_report(args.markdown, "instance_scales.json", header, lines, rows)


if __name__ == "__main__":
    sys.exit(main())
