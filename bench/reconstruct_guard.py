"""The guard for changes that must not move Reconstruct's results: the quick harness's scenes,
the full harness sizes and the real bunny scan, run through one `infermod reconstruct` binary
and compared object by object with another's run (or with a recorded one).

    .venv/bin/python bench/reconstruct_guard.py scenes                # make the clouds once (bench/out/guard)
    .venv/bin/python bench/reconstruct_guard.py run --cli OLD --out old.json
    .venv/bin/python bench/reconstruct_guard.py run --cli build/native/infermod --out new.json
    .venv/bin/python bench/reconstruct_guard.py compare old.json new.json   # exit 1 when anything moved
    .venv/bin/python bench/reconstruct_guard.py eval new.json --metric both  # F1 under add-s and strict

`scenes` makes every cloud with one binary (--cli), so both runs read the same bytes. `run`
reconstructs each cloud without solids (the poses do not depend on them) and records, per
object, its template and pose; with --other it also times each scene with solids, alternating
the two binaries three times. `compare` passes when every scene found the same templates in the
same order with every pose entry within --tolerance.

tests/python/test_results_unchanged.py runs the small scenes (TEST_SCENES) against the committed
tests/data/reconstruct_reference.json, written by `run --scenes q1 q2 q3 q4 bunny --out ...`; a
change that moves results on purpose records it anew and says why in its commit.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from common import OUT, REPO, git_revision, machine

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
WORK = os.path.join(OUT, "guard")
#: The scenes the test suite checks against the committed reference (under a minute on 2 cores).
TEST_SCENES = ["q1", "q2", "q3", "q4", "bunny"]
#: Scenes whose templates are made here rather than read from ../shared/data.
OWN_TEMPLATES = {"Box", "NotchedBox"}
YCB = ["CrackerBox", "MustardBottle", "PowerDrill", "TomatoSoupCan", "PottedMeatCan", "Banana", "MasterChefCan",
       "GelatinBox"]


def quick_scenes():
    """(key, templates, pile args, scan args, reuse-pile-of) of the quick harness (run_benchmarks.suite)."""
    ycb = {n: None for n in YCB}
    scan = dict(views=5, resolution=150)
    return [
        ("q1", ycb, dict(count=12), scan, None),
        ("q2", {"Box": None, "NotchedBox": None}, dict(count=8), scan, None),
        ("q3", None, None, dict(scan, noise=0.05, noise_of="own"), "q1"),
        ("q3b", None, None, dict(scan, noise=0.05, noise_of="largest"), "q1"),
        ("q4", None, None, dict(views=1, resolution=240), "q1"),
        ("q5", dict(ycb, Bunny=None), dict(count=12, mix=dict({n: 1 for n in YCB}, Bunny=1)), scan, None),
    ]


def size_scenes():
    """The harness sizes (bench_reconstruct_sizes.CASES)."""
    ycb = {n: None for n in YCB}
    return [("s24", ycb, dict(count=24), dict(views=5, resolution=260), None),
            ("s24s", ycb, dict(count=24), dict(views=5, resolution=140), None),
            ("s60", ycb, dict(count=60), dict(views=6, resolution=450), None)]


def template_paths(work):
    """Template files by name: the box pair written into work, the rest from ../shared/data."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from run_benchmarks import make_templates
    return make_templates(os.path.join(work, "templates"), with_shared=os.path.isdir(SHARED))


def needs_shared(key):
    """Whether a scene needs ../shared/data (the YCB meshes, the bunny)."""
    rows = {k: (t, r) for k, t, _, _, r in quick_scenes() + size_scenes()}
    if key not in rows:
        return True
    tset, reuse = rows[key]
    return not set(rows[reuse][0] if reuse else tset) <= OWN_TEMPLATES


def call(args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed:\n%s%s" % (" ".join(map(str, args)), r.stdout[-2000:], r.stderr[-2000:]))
    return r.stdout


def make_scenes(cli, sizes=True, work=WORK, keys=None):
    """Writes work/<key>.ply (+ .json with its templates and viewpoint) for every scene (or
    those in keys, with the piles they reuse)."""
    os.makedirs(work, exist_ok=True)
    paths = template_paths(work)
    rows = quick_scenes() + (size_scenes() if sizes else [])
    if keys is not None:
        wanted = set(keys) | {r for k, _, _, _, r in rows if k in keys and r}
        rows = [row for row in rows if row[0] in wanted]
    piles = {}
    for key, tset, pile, scan, reuse in rows:
        scene = os.path.join(work, key + ".scene.json")
        if reuse:
            scene, tnames = piles[reuse]
        else:
            tnames = list(tset)  # the harness order: the pile depends on it
            args = [cli, "pile", "--count", pile["count"], "--seed", 1, "--out", scene]
            for n in tnames:
                args += ["--template", "%s=%s" % (n, paths[n])]
            if pile.get("mix"):
                args += ["--mix", ",".join("%s:%s" % kv for kv in pile["mix"].items())]
            call(args)
            piles[key] = (scene, tnames)
        cloud = os.path.join(work, key + ".ply")
        call([cli, "scan", scene, "--out", cloud, "--views", scan["views"], "--resolution", scan["resolution"],
              "--noise", scan.get("noise", 0.0), "--noise-of", scan.get("noise_of", "own"), "--normals", "estimated",
              "--seed", 1, "--json", cloud + ".scan.json"])
        info = json.load(open(cloud + ".scan.json"))
        viewpoint = info["viewpoints"][0] if len(info["viewpoints"]) == 1 else None
        json.dump({"cloud": cloud, "truth": scene, "templates": {n: paths[n] for n in tnames}, "viewpoint": viewpoint},
                  open(os.path.join(work, key + ".json"), "w"), indent=1)
        print("scene", key, info["points"], "points", flush=True)
    bunny = os.path.join(SHARED, "bunny")
    if os.path.isdir(bunny) and (keys is None or "bunny" in keys):
        json.dump({"cloud": os.path.join(bunny, "bun000_scan.ply"), "truth": None,
                   "templates": {"bunny": os.path.join(bunny, "bun_zipper.ply")}, "viewpoint": None},
                  open(os.path.join(work, "bunny.json"), "w"), indent=1)


def scene_keys(work=WORK):
    keys = [k for k, *_ in quick_scenes() + size_scenes()] + ["bunny"]
    return [k for k in keys if os.path.exists(os.path.join(work, k + ".json"))]


def reconstruct(cli, key, out, solids, work=WORK):
    s = json.load(open(os.path.join(work, key + ".json")))
    args = [cli, "reconstruct", s["cloud"], "--out", out, "--priors-cache", os.path.join(work, "priors.bin")]
    for n, p in s["templates"].items():
        args += ["--template", "%s=%s" % (n, p)]
    if s["viewpoint"] is not None:
        args += ["--viewpoint", ",".join("%.9g" % x for x in s["viewpoint"])]
    if not solids:
        args.append("--no-solids")
    t = time.perf_counter()
    call(args)
    secs = time.perf_counter() - t
    r = json.load(open(os.path.join(out, "RESULT.json")))
    return secs, [{"template": o["template"], "pose": o["pose"], "found_by": o.get("found_by"),
                   "tolerance_factor": o.get("tolerance_factor")} for o in r["objects"]], r.get("timings_s", {})


def run_scenes(cli, keys, work=WORK, other=None):
    """The record of a run: per scene its objects (template, pose) and times."""
    record = {"cli": cli, "machine": machine(), "revision": git_revision(), "scenes": {}}
    for key in keys:
        folder = os.path.join(work, "run", key)
        secs, objects, timings = reconstruct(cli, key, folder, solids=False, work=work)
        entry = {"objects": objects, "seconds_no_solids": secs, "timings": timings}
        if other:
            # Alternate the two binaries, solids on, three times each: the machine is noisy.
            for rep in range(3):
                for name, exe in (("seconds", cli), ("other_seconds", other)):
                    t, _, _ = reconstruct(exe, key, folder + "_timed", solids=True, work=work)
                    entry.setdefault(name, []).append(t)
        record["scenes"][key] = entry
        print(key, len(objects), "objects", "%.1f s" % secs, flush=True)
    return record


def run(cli, out_path, other=None, keys=None):
    json.dump(run_scenes(cli, keys or scene_keys(), other=other), open(out_path, "w"), indent=1)


def evaluate_record(cli, record, work=WORK, metric="strict"):
    """F1 and correct/found of every scene with a truth, scored by `infermod eval --metric
    metric` on the record's objects (strict: ADD over the template's symmetries below 10% of the
    diameter; add-s: closest-point ADD-S, the figures before issue 18), with BOP's AR of MSSD and
    the templates of the true objects that were not correct."""
    out = {}
    for key, entry in record["scenes"].items():
        scene = json.load(open(os.path.join(work, key + ".json")))
        if not scene["truth"]:
            continue
        folder = os.path.join(work, "eval", key)
        os.makedirs(folder, exist_ok=True)
        result = os.path.join(folder, "RESULT.json")
        json.dump({"format": "infermod-result", "version": 1, "objects": entry["objects"]}, open(result, "w"))
        report = os.path.join(folder, "eval_%s.json" % metric)
        call([cli, "eval", "--truth", scene["truth"], "--result", result, "--metric", metric, "--json", report])
        ev = json.load(open(report))
        out[key] = {"f1": ev["f1"], "correct": ev["correct"], "found": len(entry["objects"]), "truth": len(ev["truth_objects"]),
                    "ar": ev.get("average_recall_mssd"),
                    "not_correct": [t["template"] for t in ev["truth_objects"] if t["outcome"] != "correct"],
                    "truth_objects": ev["truth_objects"]}
    return out


def metric_table(cli, record, work=WORK):
    """Markdown: per scene F1 and correct under add-s (the old figures) and strict, AR MSSD, and
    the true objects strict scoring no longer calls correct (with their ADD as % of the diameter)."""
    old, new = evaluate_record(cli, record, work, "add-s"), evaluate_record(cli, record, work, "strict")
    rows = ["| scene | objects | found | F1 add-s | correct add-s | F1 strict | correct strict | AR MSSD | correct under add-s only (ADD % of diameter) |",
            "|---|---|---|---|---|---|---|---|---|"]
    for key in old:
        a, b = old[key], new[key]
        lost = ["%s (%.0f)" % (ta["template"], 100 * tb["add"]) for ta, tb in zip(a["truth_objects"], b["truth_objects"])
                if ta["outcome"] == "correct" and tb["outcome"] != "correct"]
        rows.append("| %s | %d | %d | %.3f | %d | %.3f | %d | %.3f | %s |" % (
            key, a["truth"], a["found"], a["f1"], a["correct"], b["f1"], b["correct"], b["ar"], ", ".join(lost) or "-"))
    return "\n".join(rows)


def pose_shift(a, b):
    """The largest difference of any pose entry between two runs of one scene (None when the
    objects differ)."""
    oa, ob = a["objects"], b["objects"]
    if [o["template"] for o in oa] != [o["template"] for o in ob]:
        return None
    return max([max(abs(x - y) for x, y in zip(p["pose"], q["pose"])) for p, q in zip(oa, ob)] or [0.0])


def timing_report(before, after, work=WORK):
    """Markdown: per scene the objects, whether they moved, and the median wall seconds of the
    two binaries timed alternately in after's run (after = --cli, before = --other)."""
    import statistics
    rows = ["| scene | points | objects | poses moved by | before s (median of 3) | after s (median of 3) | after / before |",
            "|---|---|---|---|---|---|---|"]
    ratios = []
    for key, entry in after["scenes"].items():
        cloud = json.load(open(os.path.join(work, key + ".json")))["cloud"]
        points = _ply_points(cloud)
        shift = pose_shift(before["scenes"][key], entry) if key in before["scenes"] else None
        new, old = statistics.median(entry["seconds"]), statistics.median(entry["other_seconds"])
        ratios.append(new / old)
        rows.append("| %s | %d | %d | %s | %.2f | %.2f | %.2f |" % (
            key, points, len(entry["objects"]), "objects differ" if shift is None else "%.1g" % shift, old, new, new / old))
    rows.append("")
    rows.append("Geometric mean of after / before: %.3f." % (statistics.geometric_mean(ratios)))
    return "\n".join(rows)


def _ply_points(path):
    with open(path, "rb") as fh:
        for line in fh:
            if line.startswith(b"element vertex"):
                return int(line.split()[2])
            if line.startswith(b"end_header"):
                break
    return 0


def strict_match_problems(cli, reference, record, work=WORK, threshold=0.05):
    """Problems found when each scene of record is scored against reference's objects as its
    truth by `infermod eval`'s strict metric (ADD over the template's symmetries under threshold
    x the diameter): an object missing, extra or moved farther. Unlike compare_records it
    ignores the order of the finds and the floating-point differences between CPUs (an Intel
    Xeon's and an AMD EPYC's runs differ by up to 2e-5 in pose entries, and a can may come out
    turned by one of its symmetries)."""
    problems = []
    for key in sorted(set(reference["scenes"]) | set(record["scenes"])):
        if key not in reference["scenes"] or key not in record["scenes"]:
            problems.append("%s: only in one record" % key)
            continue
        scene = json.load(open(os.path.join(work, key + ".json")))
        folder = os.path.join(work, "match", key)
        os.makedirs(folder, exist_ok=True)
        truth, result, report = (os.path.join(folder, n) for n in ("reference.json", "RESULT.json", "eval.json"))
        ref = reference["scenes"][key]["objects"]
        json.dump({"format": "infermod-scene", "version": 1, "source": "bench/reconstruct_guard.py",
                   "templates": [{"name": n, "path": p} for n, p in scene["templates"].items()],
                   "objects": [{"template": o["template"], "pose": o["pose"]} for o in ref], "ground": None},
                  open(truth, "w"))
        found = record["scenes"][key]["objects"]
        json.dump({"format": "infermod-result", "version": 1, "objects": found}, open(result, "w"))
        call([cli, "eval", "--truth", truth, "--result", result, "--threshold", threshold, "--samples", 1000,
              "--no-self-intersections", "--json", report])
        ev = json.load(open(report))
        moved = ["%s (%s)" % (t["template"], t["outcome"]) for t in ev["truth_objects"] if t["outcome"] != "correct"]
        if moved or len(found) != len(ref):
            problems.append("%s: %d of %d reference objects within %g of the diameter, %d found%s" % (
                key, ev["correct"], len(ref), threshold, len(found), "; not: " + ", ".join(moved) if moved else ""))
    return problems


def compare_records(a, b, tolerance=1e-6):
    """Problems found between two records (empty when nothing moved)."""
    problems = []
    for key in sorted(set(a["scenes"]) | set(b["scenes"])):
        if key not in a["scenes"] or key not in b["scenes"]:
            problems.append("%s: only in one record" % key)
            continue
        oa, ob = a["scenes"][key]["objects"], b["scenes"][key]["objects"]
        ta, tb = [o["template"] for o in oa], [o["template"] for o in ob]
        if ta != tb:
            problems.append("%s: objects %s vs %s" % (key, ta, tb))
            continue
        worst = max([max(abs(x - y) for x, y in zip(p["pose"], q["pose"])) for p, q in zip(oa, ob)] or [0.0])
        if worst > tolerance:
            problems.append("%s: a pose moved by %.3g" % (key, worst))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("scenes")
    s.add_argument("--cli", default=os.path.join(REPO, "build", "native", "infermod"))
    s.add_argument("--no-sizes", action="store_true", help="only the quick harness scenes and the bunny")
    r = sub.add_parser("run")
    r.add_argument("--cli", default=os.path.join(REPO, "build", "native", "infermod"))
    r.add_argument("--other", help="a second CLI timed alternately with --cli (solids on)")
    r.add_argument("--out", required=True)
    r.add_argument("--scenes", nargs="*")
    t = sub.add_parser("report")
    t.add_argument("before", help="a record of the old binary (its objects)")
    t.add_argument("after", help="a record run with --other OLD (its objects and both timings)")
    e = sub.add_parser("eval")
    e.add_argument("record")
    e.add_argument("--cli", default=os.path.join(REPO, "build", "native", "infermod"))
    e.add_argument("--work", default=WORK)
    e.add_argument("--metric", choices=["strict", "add-s", "both"], default="strict",
                   help="both: a markdown table of the two side by side")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--tolerance", type=float, default=1e-6)
    args = ap.parse_args()
    if args.cmd == "scenes":
        make_scenes(args.cli, sizes=not args.no_sizes)
    elif args.cmd == "report":
        print(timing_report(json.load(open(args.before)), json.load(open(args.after))))
    elif args.cmd == "eval" and args.metric == "both":
        print(metric_table(args.cli, json.load(open(args.record)), args.work))
    elif args.cmd == "eval":
        for key, v in evaluate_record(args.cli, json.load(open(args.record)), args.work, args.metric).items():
            print("%-5s F1 %.3f  %d correct of %d found, %d objects, AR MSSD %.3f" % (
                key, v["f1"], v["correct"], v["found"], v["truth"], v["ar"]))
    elif args.cmd == "run":
        run(args.cli, args.out, args.other, args.scenes)
    else:
        problems = compare_records(json.load(open(args.a)), json.load(open(args.b)), args.tolerance)
        for p in problems:
            print(p)
        print("unchanged" if not problems else "%d scene(s) moved" % len(problems))
        sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
