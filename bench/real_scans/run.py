"""The real-scan suite (issue 18 item 6): every case of bench/real_scans/cases.json, every method,
in one run, scored by `infermod eval` against the reference poses; writes
bench/out/real_scans.md (and .json) and the "Real scans (issue 18)" section of BENCHMARKS.md.

    .venv/bin/python bench/real_scans/run.py                   # every case, every method
    .venv/bin/python bench/real_scans/run.py --case pcl_milk --methods pcl,open3d
    .venv/bin/python bench/real_scans/run.py --no-benchmarks-md  # leave BENCHMARKS.md alone

Methods, each timed as the wall (and CPU) time of its own processes, with a per-case timeout:
  infermod  `build/native/infermod reconstruct` with the templates as given (no unit, no
            viewpoint beyond what the file records); a refusal is a failure with its first line.
  open3d    Open3D 0.19 FPFH + RANSAC + ICP (bench/real_scans/o3d_peer.py).
  pcl       PCL 1.13 SHOT + Hough 3D + ICP (bench/real_scans/pcl_peer/, built here into
            bench/out/pcl_peer_build/ with /usr/bin/cmake).
The peers get the templates as point samples in the scene's units (a mesh sampled with 20000
points and its face normals, a point template as it is, a mm template scaled by its known factor);
infermod gets the files.

The data are read from ../shared/data; without it the suite says so and exits 0. Everything
written goes to bench/out/ (the crops of the tabletop frames, scoring meshes, results).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))
import real_cases as rc  # noqa: E402
from common import git_revision, machine  # noqa: E402

OUT = os.path.join(rc.REPO, "bench", "out")
CMAKE, NINJA = "/usr/bin/cmake", "/usr/bin/ninja"
METHODS = ("infermod", "open3d", "pcl")
LABELS = {"infermod": "infermod", "open3d": "Open3D 0.19 FPFH+RANSAC+ICP", "pcl": "PCL 1.13 SHOT+Hough3D+ICP"}
PEER_SAMPLES = 20000
SECTION = "## Real scans (issue 18)"


class Run:
    """One process's outcome: wall and CPU seconds, return code (None: timed out), output."""

    def __init__(self, cmd, timeout, log):
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        # A session of its own, so a timeout ends the process and anything it started, nothing else.
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            self.out, self.err = p.communicate(timeout=timeout)
            self.rc = p.returncode
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            self.out, self.err = p.communicate()
            self.rc = None
        self.wall = time.perf_counter() - t
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        self.cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
        with open(log, "w") as f:
            f.write("$ %s\n# rc %s, %.1f s wall, %.1f s CPU\n--- stdout\n%s\n--- stderr\n%s\n"
                    % (" ".join(map(str, cmd)), self.rc, self.wall, self.cpu, self.out, self.err))

    def why(self, timeout):
        """The failure in a line: the timeout, or the first line of the error."""
        if self.rc is None:
            return "timeout after %d s" % timeout
        lines = [ln.strip() for ln in (self.err or self.out).splitlines() if ln.strip()]
        # A program's own message first (PCL prints harmless "Failed to find match for field"
        # warnings before it), then a Python exception's last line, then anything.
        own = [ln for ln in lines if re.match(r"(pcl_peer:|o3d_peer:|infermod: error|error:)", ln)]
        exc = [ln for ln in lines if re.match(r"\w+(Error|Exception): ", ln)]
        return (own or exc[-1:] or lines or ["exit code %d" % self.rc])[0][:200]


def check(cmd, what):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (what, r.returncode, (r.stderr or r.stdout).strip()[:500]))
    return r.stdout


def build_pcl_peer():
    """Configures and builds the PCL peer into bench/out/pcl_peer_build; (exe, None) or (None, why)."""
    build = os.path.join(OUT, "pcl_peer_build")
    try:
        if not os.path.exists(os.path.join(build, "build.ninja")):
            check([CMAKE, "-S", os.path.join(HERE, "pcl_peer"), "-B", build, "-G", "Ninja",
                   "-DCMAKE_MAKE_PROGRAM=" + NINJA, "-DCMAKE_BUILD_TYPE=Release"], "configuring the PCL peer")
        check([CMAKE, "--build", build, "-j", "2"], "building the PCL peer")
    except (RuntimeError, OSError) as e:
        return None, str(e).splitlines()[0]
    return os.path.join(build, "pcl_peer"), None


def has_normals(exe, path):
    return "normals:  yes" in check([exe, "info", path], "infermod info")


def prepare(case, work, exe, o3d):
    """The case's inputs in work/: the scene (cropped when the case says so), eval's geometry
    per template, the peers' point models (meters) and the ADD points (template file units)."""
    scene = rc.repo_path(case["scene"])
    notes = []
    if case.get("crop_z"):
        cropped = os.path.join(work, "scene_z%g.ply" % case["crop_z"])
        kept, total = rc.crop_ply_z(scene, cropped, case["crop_z"])
        notes.append("cropped to z < %g m: %d of %d points" % (case["crop_z"], kept, total))
        scene = cropped
    geometry, models, add_points = {}, {}, {}
    for t in case["templates"]:
        name, path, scale = t["name"], rc.repo_path(t["path"]), float(t.get("scale", 1.0))
        if t["kind"] == "mesh":
            geometry[name] = path
            mesh = o3d.io.read_triangle_mesh(path)
            o3d.utility.random.seed(1)
            pc = mesh.sample_points_uniformly(PEER_SAMPLES, use_triangle_normal=True)
        else:
            # eval scores with a mesh; a point template gets one made by `infermod mesh`, used for
            # scoring alone (never given to a method).
            geometry[name] = os.path.join(work, "%s_scoring_mesh.ply" % name)
            cmd = [exe, "mesh", path, "--out", geometry[name]]
            if not has_normals(exe, path):
                cmd.insert(2, "--estimate-normals")
            check(cmd, "infermod mesh of the point template %s" % name)
            pc = o3d.io.read_point_cloud(path, remove_nan_points=True, remove_infinite_points=True)
        add_points[name] = np.asarray(pc.points, dtype=np.float64).copy()
        pc.scale(scale, center=np.zeros(3))
        models[name] = (os.path.join(work, "%s_peer_points.pcd" % name), scale)
        o3d.io.write_point_cloud(models[name][0], pc)
    return scene, geometry, models, add_points, notes


def pcl_result(poses_json, models, out):
    """The PCL peer's poses (of the scaled model points) as a RESULT.json of the template files."""
    p = json.load(open(poses_json))
    objects = []
    for i in p["instances"]:
        pose = rc.with_scale(np.asarray(i["pose"], dtype=np.float64).reshape(4, 4), models[i["template"]][1])
        objects.append({"template": i["template"], "pose": pose.reshape(-1).tolist(), "score": float(i["correspondences"])})
    json.dump({"format": "infermod-result", "version": 1, "method": p["method"], "seconds": p["seconds"]["total"],
               "objects": objects}, open(out, "w"), indent=1)


def score(exe, truth_scene, result, folder, truth_objects, add_points, camera=None):
    """eval's verdict plus ADD / diameter of each correct find; with camera (eval's --camera
    value) BOP's MSPD too."""
    ev_path = os.path.join(folder, "eval.json")
    cmd = [exe, "eval", "--truth", truth_scene, "--result", result, "--json", ev_path, "--no-self-intersections"]
    check(cmd + (["--camera", camera] if camera else []), "infermod eval")
    ev = json.load(open(ev_path))
    found = json.load(open(result))["objects"]
    adds = []
    for j, t in enumerate(ev["truth_objects"]):
        if t["outcome"] != "correct":
            continue
        if "add" in t:  # eval's own ADD, minimized over the template's symmetries
            adds.append(t["add"])
            continue
        name, _, truth_pose = truth_objects[j]
        fp = np.asarray(found[t["found"]]["pose"], dtype=np.float64).reshape(4, 4)
        adds.append(rc.add_error(add_points[name], truth_pose, fp) / t["diameter"])
    return {"true": ev["true_objects"], "found": ev["found_objects"], "correct": ev["correct"], "recall": ev["recall"],
            "ar_mssd": ev.get("average_recall_mssd"), "ar_mspd": ev.get("average_recall_mspd"),
            "precision": ev["precision"], "add": adds, "spurious": ev["spurious"], "duplicates": ev["duplicates"],
            "wrong_template": ev["errors"]["wrong_template"], "wrong_orientation": ev["errors"]["wrong_orientation"]}


def run_method(method, case, scene, models, folder, args, pcl_exe, pcl_why):
    """Runs one method; returns (RESULT.json path or None, record)."""
    os.makedirs(folder, exist_ok=True)
    result = os.path.join(folder, "RESULT.json")
    log = os.path.join(folder, "log.txt")
    if method == "infermod":
        # No prior cache: the peers compute their model features in every run, so infermod
        # analyzes its templates in every run too (the per-user cache is on by default).
        cmd = [args.infermod, "reconstruct", scene, "--out", folder, "--report", result, "--priors-cache", "none"]
        for t in case["templates"]:
            cmd += ["--template", "%s=%s" % (t["name"], rc.repo_path(t["path"]))]
        for kv in args.infermod_set:
            cmd += ["--set", kv]
        params = "; ".join(["defaults" if not args.infermod_set else " ".join(args.infermod_set), "templates as given"])
    elif method == "open3d":
        cmd = [sys.executable, os.path.join(HERE, "o3d_peer.py"), "--scene", scene, "--voxel", str(case["open3d"]["voxel"]),
               "--out", result] + sum([["--model", "%s=%s:%g" % (n, p, s)] for n, (p, s) in models.items()], [])
        params = "voxel %g m" % case["open3d"]["voxel"]
    else:
        if pcl_exe is None:
            return None, {"why": "PCL peer unavailable: %s" % pcl_why, "wall": None, "cpu": None, "params": ""}
        p = case["pcl"]
        poses = os.path.join(folder, "poses.json")
        cmd = [pcl_exe, "--scene", scene, "--out", poses, "--threads", "2"] + sum(
            [["--%s" % k.replace("_", "-"), str(v)] for k, v in p.items()], []) + sum(
            [["--model", "%s=%s" % (n, path)] for n, (path, _) in models.items()], [])
        params = ", ".join("%s %g" % (k, v) for k, v in p.items() if not isinstance(v, str))
    r = Run(cmd, args.timeout, log)
    rec = {"wall": r.wall, "cpu": r.cpu, "params": params, "why": ""}
    if r.rc != 0:
        rec["why"] = r.why(args.timeout)
        return None, rec
    if method == "pcl":
        pcl_result(poses, models, result)
    if not os.path.exists(result):
        rec["why"] = "no RESULT.json written"
        return None, rec
    return result, rec


def run_case(case, args, pcl_exe, pcl_why, o3d, previous=None):
    """Runs every method on one case and scores it. previous: the records of an earlier run of
    this case (--rescore): their results are scored again instead of running the methods."""
    work = os.path.join(args.out, case["name"])
    os.makedirs(work, exist_ok=True)
    scene, geometry, models, add_points, notes = prepare(case, work, args.infermod, o3d)
    truth, no_truth = rc.read_truth(case)
    truth_scene = None
    if truth is not None:
        truth_scene = os.path.join(work, "truth_eval.json")
        json.dump(rc.eval_scene(truth, geometry), open(truth_scene, "w"), indent=1)
    rows = []
    for method in args.methods if previous is None else [r["method"] for r in previous]:
        if previous is None:
            print("%s: %s ..." % (case["name"], method), flush=True)
            result, rec = run_method(method, case, scene, models, os.path.join(work, method), args, pcl_exe, pcl_why)
        else:
            rec = {k: v for k, v in next(r for r in previous if r["method"] == method).items()
                   if k not in ("score", "found") and not (k == "why" and v.startswith("no reference yet"))}
            result = rec.get("result")
        rec.update(case=case["name"], method=method, result=result)
        if result and truth_scene:
            try:
                rec["score"] = score(args.infermod, truth_scene, result, os.path.join(work, method), truth, add_points,
                                     rc.truth_camera(case))
            except RuntimeError as e:
                rec["why"] = str(e).splitlines()[0][:200]
        elif result:
            rec["found"] = len(json.load(open(result))["objects"])
            rec["why"] = no_truth
        print("  %s" % summary(rec), flush=True)
        rows.append(rec)
    return {"name": case["name"], "what": case.get("what", ""), "notes": notes, "truth": no_truth or "%d object%s" % (len(truth), "" if len(truth) == 1 else "s"),
            "rows": rows}


def summary(rec):
    s = rec.get("score")
    t = "%.1f s" % rec["wall"] if rec.get("wall") is not None else "-"
    if s:
        return "%d/%d correct, %d found, %s" % (s["correct"], s["true"], s["found"], t)
    return "%s (%s)" % (rec["why"] or "%d found" % rec.get("found", 0), t)


def fmt_row(case, rec):
    s = rec.get("score")
    wall = "%.1f" % rec["wall"] if rec.get("wall") is not None else "-"
    cpu = "%.1f" % rec["cpu"] if rec.get("cpu") is not None else "-"
    if s:
        add = ("%.3f" % np.mean(s["add"]) + (" (max %.3f)" % max(s["add"]) if len(s["add"]) > 1 else "")) if s["add"] else "-"
        errs = ", ".join("%d %s" % (s[k], k.replace("_", " ")) for k in ("wrong_template", "wrong_orientation", "duplicates", "spurious") if s[k])
        ar = "%.2f" % s["ar_mssd"] if s.get("ar_mssd") is not None else "-"
        arp = "%.2f" % s["ar_mspd"] if s.get("ar_mspd") is not None else "-"
        return "| %s | %s | %d/%d | %d | %.2f | %.2f | %s | %s | %s | %s | %s | %s | %s |" % (
            case, LABELS[rec["method"]], s["correct"], s["true"], s["found"], s["recall"], s["precision"], ar, arp, add, wall, cpu,
            rec["params"], errs or "")
    found = str(rec["found"]) if "found" in rec else "-"
    return "| %s | %s | - | %s | - | - | - | - | - | %s | %s | %s | %s |" % (case, LABELS[rec["method"]], found, wall, cpu, rec["params"],
                                                                    rec["why"].replace("|", "/"))


def report(cases, args, load0, load1, started, seconds):
    L = [SECTION, "",
         "Real scans with reference poses, every method in the same run (bench/real_scans/, docs/real_scans.md). "
         "Recall and precision from `infermod eval` with its strict metric (correct: ADD under 0.1 of the diameter, "
         "minimized over the template's own symmetries, docs/symmetry.md); the pose error is that ADD over the "
         "diameter, averaged over the correct finds; AR (MSSD) is BOP's average recall of MSSD over thresholds 0.05-0.5 of the diameter; AR (MSPD), where the reference records the camera's intrinsics, that of MSPD over 5-50 px x width/640. Seconds: wall time of the method's processes (CPU "
         "seconds beside it: the machine is shared), per-case timeout %d s. The peers are given the templates in the "
         "scene's units (the parasaurolophus scaled by its known 0.001) as point samples; infermod is given the "
         "files as they are, with no unit and no viewpoint beyond what the file records." % args.timeout, "",
         "Machine: %s  " % machine(),
         "Revision: %s (infermod %s, %s); started %s; %.0f s in all%s.  " % (
             args.revision, args.infermod_version, args.infermod, started, seconds,
             "; rescored %s against the references present then" % time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
             if args.rescore else ""),
         "Command: `.venv/bin/python bench/real_scans/run.py%s`  " % (" " + " ".join(args.argv) if args.argv else ""),
         "Load average (1, 5, 15 min) before: %.2f %.2f %.2f; after: %.2f %.2f %.2f." % (tuple(load0) + tuple(load1)), ""]
    if args.note:
        L += [args.note, ""]
    L += [
         "| case | method | correct | found | recall | precision | AR (MSSD) | AR (MSPD) | ADD / diameter | wall s | CPU s | parameters | notes |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        for rec in c["rows"]:
            L.append(fmt_row(c["name"], rec))
    L += ["", "Cases:", ""]
    for c in cases:
        L.append("- **%s**: %s. Reference: %s.%s" % (c["name"], c["what"], c["truth"],
                                                    (" " + "; ".join(c["notes"]) + ".") if c["notes"] else ""))
    return "\n".join(L) + "\n"


def update_benchmarks_md(section):
    path = os.path.join(rc.REPO, "BENCHMARKS.md")
    text = open(path).read()
    if SECTION in text:
        start = text.index(SECTION)
        nxt = re.search(r"^## ", text[start + len(SECTION):], re.M)
        end = start + len(SECTION) + nxt.start() if nxt else len(text)
        text = text[:start] + section + ("\n" if nxt else "") + text[end:]
    else:
        text = text.rstrip("\n") + "\n\n" + section
    open(path, "w").write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default=rc.CASES)
    ap.add_argument("--case", action="append", help="run only this case (repeat for several)")
    ap.add_argument("--methods", default=",".join(METHODS), help="comma-separated of %s" % ", ".join(METHODS))
    ap.add_argument("--timeout", type=int, default=300, help="seconds per method and case (default 300)")
    ap.add_argument("--infermod", default=None, help="the CLI (default build/native/infermod; with --rescore, the last run's)")
    ap.add_argument("--out", default=os.path.join(OUT, "real_scans"))
    ap.add_argument("--no-benchmarks-md", action="store_true", help="write bench/out only")
    ap.add_argument("--note", default="", help="a paragraph for the report's header (e.g. which build ran)")
    ap.add_argument("--infermod-set", action="append", default=[], metavar="KEY=VALUE",
                    help="an option for infermod's runs (repeat for several), as its --set takes it")
    ap.add_argument("--rescore", action="store_true", help="score the last run's results (bench/out/real_scans.json) "
                    "against the references present now, without running the methods again")
    args = ap.parse_args()
    # The command as reported, without the note (which the report prints on its own).
    argv = sys.argv[1:]
    args.argv = [a for i, a in enumerate(argv) if a != "--note" and (i == 0 or argv[i - 1] != "--note")
                 and not a.startswith("--note=")]
    args.methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    bad = [m for m in args.methods if m not in METHODS]
    if bad:
        sys.exit("--methods: unknown %s (known: %s)" % (", ".join(bad), ", ".join(METHODS)))
    if not os.path.isdir(rc.SHARED):
        print("real-scan suite skipped: %s is absent (the team's real data; see docs/real_scans.md)" % rc.SHARED)
        return
    measured = args.out.rstrip("/") + ".json"
    if args.rescore and not os.path.exists(measured):
        sys.exit("--rescore: %s is absent (no earlier run to score again)" % measured)
    if args.infermod is None:
        args.infermod = json.load(open(measured))["infermod"] if args.rescore else os.path.join(rc.REPO, "build", "native", "infermod")
    if not os.path.exists(args.infermod):
        sys.exit("the infermod CLI is missing at %s: run `python3 build_addon.py` or pass --infermod" % args.infermod)
    args.infermod_version = check([args.infermod, "--version"], "infermod --version").strip()
    try:
        import open3d as o3d
    except ImportError:
        sys.exit("Open3D is missing: the suite samples the peers' templates with it (pip install -r requirements-bench.txt)")
    cases = rc.load_cases(args.cases)
    if args.case:
        unknown = set(args.case) - {c["name"] for c in cases}
        if unknown:
            sys.exit("--case: unknown %s (known: %s)" % (", ".join(sorted(unknown)), ", ".join(c["name"] for c in cases)))
        cases = [c for c in cases if c["name"] in args.case]
    os.makedirs(args.out, exist_ok=True)
    if args.rescore:
        # The last run's results scored against the references present now (a reference that
        # arrived later); its times, load and start are kept.
        last = json.load(open(measured))
        by_name = {c["name"]: c for c in cases}
        done = [run_case(by_name[c["name"]], args, None, "", o3d, c["rows"]) for c in last["cases"] if c["name"] in by_name]
        load0, load1, started, seconds = last["load_before"], last["load_after"], last["started"], last["seconds"]
        args.argv, args.infermod_version, revision = last["argv"], last["infermod_version"], last["revision"]
    else:
        pcl_exe, pcl_why = build_pcl_peer() if "pcl" in args.methods else (None, "not run")
        load0, started, t0 = os.getloadavg(), time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), time.perf_counter()
        done = [run_case(c, args, pcl_exe, pcl_why, o3d) for c in cases]
        load1, seconds, revision = os.getloadavg(), time.perf_counter() - t0, git_revision()
        json.dump({"cases": done, "load_before": load0, "load_after": load1, "started": started, "seconds": seconds,
                   "argv": args.argv, "infermod": args.infermod, "infermod_version": args.infermod_version,
                   "revision": revision},
                  open(measured, "w"), indent=1)
    args.revision = revision
    text = report(done, args, load0, load1, started, seconds)
    open(args.out.rstrip("/") + ".md", "w").write(text.replace(SECTION, "# Real scans (issue 18)", 1))
    if not args.no_benchmarks_md:
        update_benchmarks_md(text)
    print(text)


if __name__ == "__main__":
    main()
