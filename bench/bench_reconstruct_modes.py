"""infermod reconstruct in its default mode and in the dissertation's choices (--preset dissertation) on
the same clouds: the harness's scenes (bench/run_benchmarks.py must have run first) and the real
bunny scan. Recognition only (no solids), scored by `infermod eval`. Writes
bench/out/reconstruct_modes.md.

    .venv/bin/python bench/bench_reconstruct_modes.py [--scenes 1 2 3 4 5]
"""
import argparse
import json
import os
import subprocess
import time

from common import OUT, REPO, git_revision, machine

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
# Each mode drops one of infermod's choices (docs/reconstruct.md) and keeps the rest.
MODES = [("default", []), ("--preset dissertation", ["--preset", "dissertation"]),
         ("default, no sweep", ["--set", "sweep.enabled=false"]),
         ("default, no thinning", ["--set", "prepare.max_patch_points=0"]),
         ("default, no polish", ["--set", "verify.polish_steps="]),
         ("default, no voted rivals", ["--set", "compete.point_pairs=0"]),
         ("default, normal weight 0", ["--set", "search.normal_weight=0"]),
         ("default, --no-viewpoint", ["--no-viewpoint"]),
         ("default, no pooled sweep pass", ["--set", "sweep.pool=false"]),
         ("default, rivals by quality", ["--set", "compete.rank_noisy_by_coverage=false"])]


def run(exe, cloud, templates, out, extra):
    args = [exe, "reconstruct", cloud, "--out", out, "--no-solids", "--priors-cache", os.path.join(OUT, "modes_priors.bin")]
    for name, path in templates:
        args += ["--template", "%s=%s" % (name, path)]
    t = time.perf_counter()
    r = subprocess.run(args + extra, capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(r.stderr)
    return time.perf_counter() - t


def evaluate(exe, truth, result):
    out = result[:-5] + "_eval.json"
    subprocess.run([exe, "eval", "--truth", truth, "--result", result, "--json", out], check=True, capture_output=True)
    return json.load(open(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", nargs="*", default=["1", "2", "3", "4", "5"])
    args = ap.parse_args()
    exe = os.path.join(REPO, "build", "native", "infermod")
    cases = []
    for key in args.scenes:
        folder = os.path.join(OUT, "harness", "scene" + key)
        scene = os.path.join(folder, "scene.json")
        if not os.path.exists(scene):
            raise SystemExit("%s is missing: run bench/run_benchmarks.py first" % scene)
        s = json.load(open(scene))
        base = os.path.dirname(scene)
        templates = [(t["name"], t["path"] if os.path.isabs(t["path"]) else os.path.join(base, t["path"])) for t in s["templates"]]
        # A single view's scanner position, as the harness passes it (a PLY records none).
        info = json.load(open(os.path.join(folder, "cloud.ply.json")))
        view = ["--viewpoint", ",".join("%.9g" % x for x in info["viewpoints"][0])] if len(info["viewpoints"]) == 1 else []
        cases.append(("scene %s (%d objects)" % (key, len(s["objects"])), os.path.join(folder, "cloud.ply"), scene, templates, folder, view))
    real = os.path.join(OUT, "harness", "real_bunny", "scene.json")
    if os.path.exists(real):
        cases.append(("real bunny scan", os.path.join(SHARED, "bunny", "bun000_scan.ply"), real,
                      [("bunny", os.path.join(SHARED, "bunny", "bun_zipper.ply"))], os.path.dirname(real), []))
    rows = []
    for name, cloud, truth, templates, folder, view in cases:
        for mode, extra in MODES:
            out = os.path.join(folder, "modes", mode.replace(" ", "_").replace(",", "").replace("-", ""))
            secs = run(exe, cloud, templates, out, view + extra)
            ev = evaluate(exe, truth, os.path.join(out, "RESULT.json"))
            rows.append((name, mode, secs, ev))
            print(name, mode, "%.1f s" % secs, "F1 %.2f" % ev["f1"], flush=True)
    L = ["# Reconstruct: default vs the dissertation's choices", "",
         "Machine: %s  " % machine(), "Revision: %s; command: `.venv/bin/python bench/bench_reconstruct_modes.py --scenes %s`." % (
             git_revision(), " ".join(args.scenes)), "",
         "Same clouds as the harness above; recognition only (`--no-solids`); seconds are the whole CLI run with "
         "cached template analysis. `--preset dissertation` = moment signatures only, no sign flips, one alignment per "
         "root (Eq. 3.10), no whole-template ICP before the walk, no competition between templates, no floor "
         "removal, no purity test, box removal, no point-pair sweep, no pose polish, no coarse-pose check, tolerances "
         "down to 50%; its tolerances are still calibrated (the dissertation set them by hand). The other rows keep "
         "everything else of the default and drop one thing (the `--set` of each mode is in bench/bench_reconstruct_modes.py): "
         "the point-pair search of leftover clusters, the thinning of dense clouds (a thinned cloud gives seed patches "
         "too few points for the patch search, so there the sweep finds most objects), the pose polish, the voted "
         "rivals in the competition, the normal moments of the descriptor, the judging of a single view's candidates "
         "by what its scanner could see (scene 4, the only single view, is given its viewpoint), the sweep's last pass "
         "over all leftover points at once (for objects seen in pieces), the ranking of rival candidates by quality "
         "times coverage in a noisy cloud (scene 3; docs/reconstruct.md).", "",
         "| cloud | mode | seconds | correct | found | precision | recall | F1 | wrong template | wrong orientation | missed | duplicates |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, mode, secs, ev in rows:
        e = ev["errors"]
        L.append("| %s | %s | %.1f | %d/%d | %d | %.2f | %.2f | %.2f | %d | %d | %d | %d |" % (
            name, mode, secs, ev["correct"], ev["true_objects"], ev["found_objects"], ev["precision"], ev["recall"], ev["f1"],
            e["wrong_template"], e["wrong_orientation"], e["missed"], ev["duplicates"]))
    open(os.path.join(OUT, "reconstruct_modes.md"), "w").write("\n".join(L) + "\n")
    print("\n".join(L))


if __name__ == "__main__":
    main()
