"""Reconstruct's two solids (issue 20, "the same choice for Reconstruct's solids"): `samples`
(Algorithm 4: the placed patches' sub-samples contoured by OpenVDB, the dissertation's) against
`faces` (the template's own faces, holes capped, at the object's pose).

Scenes: the example heap of scripts/example.sh (box, notched box, can; made here the same way),
and, when ../shared is present, the real cases of bench/real_scans (run through its run.py with
`--infermod-set solid.mesh=...`). Per scene and solid: the solid stage's seconds (RESULT.json's
timings) and, over the finds that eval calls correct:
- faces of the solid over the template file's faces (point templates: no file faces, left out);
- closed: watertight per eval;
- the solid's own error: Hausdorff and mean of the two one-sided distances between the solid and
  the template file's mesh at the found pose (20k area-weighted samples each, Open3D's exact
  point-to-triangle distance), % of the template's diameter; mesh templates only;
- Chamfer to the true posed template (eval's figure, % of the diameter): the pose's error too;
- dihedrals at the template's sharp edges (edges whose normals turn by 60 degrees or more, at
  most 400 per object): 180 minus the largest normal turn of the solid's edges within 1% of the
  diameter, against the same measure on the posed template; median deviation and share within
  5 degrees. The example heap's designed templates only: the real cases' templates are scanned
  meshes, whose turns of 60 degrees are noise triangles, not edges.

Run: .venv/bin/python bench/bench_reconstruct_solids.py [--markdown bench/out/reconstruct_solids.md]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

from common import OUT, REPO, git_revision, machine, write_report
from mesh_checks import dihedrals, edge_turns, surface_distances

SOLIDS = ("samples", "faces")
REAL_CASES = ("uwa_rs1", "tabletop_000000", "tabletop_000002")
SHARP_DEGREES = 60.0
MAX_PROBES = 400
PROBE_FRACTION = 0.01  # of the diameter: solid edges this close to a probe count for its dihedral
SAMPLES = 20_000


def run(cmd, log):
    with open(log, "w") as fh:
        subprocess.run(cmd, check=True, stdout=fh, stderr=subprocess.STDOUT, cwd=REPO)


def example_heap(exe, folder):
    """The heap of scripts/example.sh: (cloud, [(name, path)], truth scene)."""
    os.makedirs(folder, exist_ok=True)
    tdir = os.path.join(folder, "templates")
    run([sys.executable, "blend_examples/make_example_templates.py", tdir], os.path.join(folder, "templates.log"))
    templates = [(n, os.path.join(tdir, n + ".obj")) for n in ("box", "notched_box", "can")]
    args = sum([["--template", "%s=%s" % t] for t in templates], [])
    truth, cloud = os.path.join(folder, "scene.json"), os.path.join(folder, "cloud.ply")
    run([exe, "pile"] + args + ["--count", "8", "--seed", "3", "--out", truth], os.path.join(folder, "pile.log"))
    run([exe, "scan", truth, "--out", cloud, "--views", "5", "--resolution", "240", "--normals", "estimated"],
        os.path.join(folder, "scan.log"))
    return cloud, args, truth


def read_mesh(path):
    import open3d as o3d

    m = o3d.io.read_triangle_mesh(path)
    return np.asarray(m.vertices, np.float64), np.asarray(m.triangles, np.int64)


def posed(v, pose):
    return v @ pose[:3, :3].T + pose[:3, 3]


def sharp_probes(v, f):
    mid, turn = edge_turns(v, f)
    probes = mid[turn >= SHARP_DEGREES]
    if len(probes) > MAX_PROBES:
        probes = probes[np.linspace(0, len(probes) - 1, MAX_PROBES).astype(int)]
    return probes


def measure_objects(result_path, eval_path, rng, dihedral):
    """Per correct find: faces, template faces, closed, own Hausdorff/mean, Chamfer to truth,
    dihedral deviations."""
    result, ev = json.load(open(result_path)), json.load(open(eval_path))
    folder = os.path.dirname(result_path)
    templates = {t["name"]: t for t in result["templates"]}
    meshes = {m["found"]: m for m in ev["meshes"]}
    rows = []
    for i, (o, verdict) in enumerate(zip(result["objects"], ev["found"])):
        if verdict["outcome"] != "correct" or "mesh" not in o or i not in meshes:
            continue
        t = templates[o["template"]]
        sv, sf = read_mesh(os.path.join(folder, o["mesh"]))
        row = {"template": o["template"], "faces": len(sf), "closed": meshes[i]["topology"]["watertight"],
               "chamfer_truth": meshes[i]["chamfer_percent"], "source": o.get("solid_source", "")}
        if not t.get("from_points"):
            tv, tf = read_mesh(t["path"])
            pose = np.asarray(o["pose"], np.float64).reshape(4, 4)
            tv = posed(tv, pose)
            diameter = ev["truth_objects"][verdict["truth"]]["diameter"]
            d1, d2 = surface_distances(sv, sf, tv, tf, rng, SAMPLES)
            probes = sharp_probes(tv, tf) if dihedral else []
            radius = PROBE_FRACTION * diameter
            dev = np.abs(dihedrals(sv, sf, probes, radius) - dihedrals(tv, tf, probes, radius)) if len(probes) else np.array([])
            row.update(template_faces=len(tf), hausdorff=100 * max(d1.max(), d2.max()) / diameter,
                       mean=100 * 0.5 * (d1.mean() + d2.mean()) / diameter, dihedral_dev=dev.tolist())
        rows.append(row)
    return rows


def summarize(scene, solid, seconds, objects):
    def mean(key):
        vals = [o[key] for o in objects if key in o]
        return float(np.mean(vals)) if vals else None

    devs = np.concatenate([o.get("dihedral_dev", []) for o in objects] + [np.array([])])
    ratios = [o["faces"] / o["template_faces"] for o in objects if "template_faces" in o]
    return {"scene": scene, "solid": solid, "solid_seconds": seconds, "correct": len(objects),
            "closed": sum(o["closed"] for o in objects), "from_template": sum(o["source"] == "template" for o in objects),
            "faces_mean": mean("faces"), "face_ratio": float(np.mean(ratios)) if ratios else None,
            "hausdorff": mean("hausdorff"), "mean": mean("mean"), "chamfer_truth": mean("chamfer_truth"),
            "dihedral_median_dev": float(np.median(devs)) if len(devs) else None,
            "within_5deg": float(np.mean(devs <= 5.0)) if len(devs) else None, "probes": int(len(devs)),
            "objects": objects}


def fmt(x, spec="%.3g"):
    return "—" if x is None else spec % x


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--infermod", default=os.path.join(REPO, "build", "native", "infermod"))
    ap.add_argument("--markdown", default=os.path.join(OUT, "reconstruct_solids.md"))
    ap.add_argument("--no-real", action="store_true", help="the example heap only")
    args = ap.parse_args()
    work = os.path.join(OUT, "reconstruct_solids")
    load, rng, rows = os.getloadavg()[0], np.random.default_rng(1), []
    cloud, template_args, truth = example_heap(args.infermod, os.path.join(work, "heap"))
    for solid in SOLIDS:
        out = os.path.join(work, "heap", solid)
        run([args.infermod, "reconstruct", cloud, "--out", out, "--set", "solid.mesh=" + solid] + template_args, out + ".log")
        ev = os.path.join(out, "eval.json")
        run([args.infermod, "eval", "--truth", truth, "--result", os.path.join(out, "RESULT.json"), "--json", ev], out + "_eval.log")
        seconds = json.load(open(os.path.join(out, "RESULT.json")))["timings_s"]["solids"]
        rows.append(summarize("example heap (8 objects)", solid, seconds, measure_objects(os.path.join(out, "RESULT.json"), ev, rng, True)))
        print(json.dumps({k: v for k, v in rows[-1].items() if k != "objects"}), flush=True)
    shared = os.path.join(os.path.dirname(REPO), "shared", "data")
    if not args.no_real and os.path.isdir(shared):
        for solid in SOLIDS:
            out = os.path.join(work, "real_" + solid)
            cmd = [sys.executable, "bench/real_scans/run.py", "--methods", "infermod", "--no-benchmarks-md", "--out", out,
                   "--infermod", args.infermod, "--infermod-set", "solid.mesh=" + solid]
            run(cmd + sum([["--case", c] for c in REAL_CASES], []), out + ".log")
            for case in REAL_CASES:
                folder = os.path.join(out, case, "infermod")
                result = os.path.join(folder, "RESULT.json")
                seconds = json.load(open(result))["timings_s"]["solids"]
                rows.append(summarize(case, solid, seconds, measure_objects(result, os.path.join(folder, "eval.json"), rng, False)))
                print(json.dumps({k: v for k, v in rows[-1].items() if k != "objects"}), flush=True)
    elif not args.no_real:
        print("real cases skipped: %s is absent" % shared)
    lines = ["| scene | solid | solid stage s | correct finds (closed, made of the template's faces) | faces (x template's) | own Hausdorff / mean, % of diameter | "
             "Chamfer to truth, % | sharp-edge dihedral: median deviation, share within 5 deg (probes) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %.3f | %d (%d, %d) | %s (%s) | %s / %s | %s | %s, %s (%d) |" % (
            r["scene"], r["solid"], r["solid_seconds"], r["correct"], r["closed"], r["from_template"], fmt(r["faces_mean"], "%.0f"),
            fmt(r["face_ratio"], "%.2fx"), fmt(r["hausdorff"]), fmt(r["mean"]), fmt(r["chamfer_truth"]),
            fmt(r["dihedral_median_dev"], "%.1f"), fmt(None if r["within_5deg"] is None else 100 * r["within_5deg"], "%.0f%%"),
            r["probes"]))
    header = ("Machine: %s. Revision %s. Load average at the start: %.1f. Command: "
              "`.venv/bin/python bench/bench_reconstruct_solids.py` (finished %s; the bench's docstring defines every "
              "column; faces and distances are means over the correct finds).\n\n" % (
                  machine(), git_revision(), load, time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())))
    write_report(args.markdown, "reconstruct_solids.json", header, lines, rows)


if __name__ == "__main__":
    sys.exit(main())
