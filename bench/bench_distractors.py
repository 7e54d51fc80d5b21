"""Harness scenes with distractors under the sensor models (issue 18): a heap of five YCB
templates among objects that are not templates (a bowl, a mug and a blob made here, and the
YCB power drill and banana left out of the template set), scanned as each sensor, then
`infermod reconstruct` with the five templates and `infermod eval` against the truth, which
leaves the distractors out (SCENE.json marks their templates "distractor": true), so a find
on one counts as false. Development figures: recognition is not tuned here.

    .venv/bin/python bench/bench_distractors.py [--sensors ideal kinect realsense laser]

Writes bench/out/distractors/ (scenes, clouds, results) and prints the table BENCHMARKS.md quotes.
"""
import argparse
import json
import math
import os
import subprocess
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
CLI = os.environ.get("INFERMOD_CLI") or os.path.join(REPO, "build", "native", "infermod")
WORK = os.path.join(REPO, "bench", "out", "distractors")
TEMPLATES = ["CrackerBox", "MustardBottle", "TomatoSoupCan", "GelatinBox", "PottedMeatCan"]
YCB_DISTRACTORS = ["PowerDrill", "Banana"]
#: instances per mesh; the templates first (the pile depends on the order)
MIX = {"CrackerBox": 2, "MustardBottle": 2, "TomatoSoupCan": 2, "GelatinBox": 2, "PottedMeatCan": 1,
       "PowerDrill": 1, "Banana": 1, "Bowl": 1, "Mug": 1, "Blob": 1}


def revolve(profile, n=48):
    """A closed solid of revolution about z: profile [(r, z)] from the axis back to the axis."""
    rings = profile[1:-1]
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = [(0.0, 0.0, profile[0][1])]
    for r, z in rings:
        v += [(r * math.cos(t), r * math.sin(t), z) for t in a]
    v.append((0.0, 0.0, profile[-1][1]))
    f, last = [], len(v) - 1
    for i in range(n):
        j = (i + 1) % n
        f.append((0, 1 + j, 1 + i))
        for k in range(len(rings) - 1):
            p, q = 1 + k * n, 1 + (k + 1) * n
            f += [(p + i, p + j, q + j), (p + i, q + j, q + i)]
        b = 1 + (len(rings) - 1) * n
        f.append((last, b + i, b + j))
    return orient(np.array(v, dtype=np.float64), np.array(f, dtype=np.int64))


def orient(v, f):
    """Flips the faces when the enclosed volume comes out negative (inward winding)."""
    vol = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6
    return v, (f[:, ::-1] if vol < 0 else f)


def torus(center, major, minor, n=32, m=12):
    v, f = [], []
    for i in range(n):
        t = 2 * np.pi * i / n
        for j in range(m):
            p = 2 * np.pi * j / m
            x = (major + minor * math.cos(p)) * math.cos(t)
            z = (major + minor * math.cos(p)) * math.sin(t)
            v.append((center[0] + x, center[1] + minor * math.sin(p), center[2] + z))
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, i * m + (j + 1) % m
            c, d = ((i + 1) % n) * m + (j + 1) % m, ((i + 1) % n) * m + j
            f += [(a, b, c), (a, c, d)]
    return orient(np.array(v), np.array(f))


def blob(radius=0.05, n=40):
    """A star-shaped lump: a sphere with low-frequency bumps."""
    v, f = [(0.0, 0.0, -radius * 0.8)], []
    rows = []
    for i in range(1, n):
        th = np.pi * i / n
        row = []
        for j in range(2 * n):
            ph = np.pi * j / n
            r = radius * (1 + 0.22 * math.sin(3 * th) * math.cos(2 * ph) + 0.12 * math.cos(5 * ph) * math.sin(th))
            row.append(len(v))
            v.append((r * math.sin(th) * math.cos(ph), r * math.sin(th) * math.sin(ph), -r * math.cos(th)))
        rows.append(row)
    v.append((0.0, 0.0, radius * 0.8))
    top = len(v) - 1
    m = 2 * n
    for j in range(m):
        f.append((0, rows[0][(j + 1) % m], rows[0][j]))
        f.append((top, rows[-1][j], rows[-1][(j + 1) % m]))
    for a, b in zip(rows[:-1], rows[1:]):
        for j in range(m):
            k = (j + 1) % m
            f += [(a[j], a[k], b[k]), (a[j], b[k], b[j])]
    return orient(np.array(v), np.array(f))


def write_obj(path, v, f):
    with open(path, "w") as fh:
        fh.writelines("v %.7g %.7g %.7g\n" % tuple(p) for p in v)
        fh.writelines("f %d %d %d\n" % tuple(int(i) + 1 for i in t) for t in f)


def analytic_distractors(folder):
    bowl = revolve([(0, 0), (0.04, 0), (0.06, 0.01), (0.08, 0.03), (0.09, 0.06), (0.09, 0.065), (0.085, 0.065),
                    (0.075, 0.037), (0.055, 0.017), (0.035, 0.012), (0, 0.012)])
    cup_v, cup_f = revolve([(0, 0), (0.042, 0), (0.042, 0.095), (0.038, 0.095), (0.038, 0.008), (0, 0.008)])
    hv, hf = torus((0.058, 0.0, 0.05), 0.022, 0.006)
    mug = (np.vstack([cup_v, hv]), np.vstack([cup_f, hf + len(cup_v)]))  # the handle overlaps the wall: a scan does not mind
    paths = {}
    for name, (v, f) in {"Bowl": bowl, "Mug": mug, "Blob": blob()}.items():
        paths[name] = os.path.join(folder, name + ".obj")
        write_obj(paths[name], v, f)
    return paths


def call(args):
    return subprocess.run([str(a) for a in args], check=True, capture_output=True, text=True)


def make_scene(work):
    paths = {n: os.path.join(SHARED, "ycb", "Ycb%s.obj" % n) for n in TEMPLATES + YCB_DISTRACTORS}
    paths.update(analytic_distractors(work))
    scene = os.path.join(work, "scene.json")
    args = [CLI, "pile", "--count", sum(MIX.values()), "--seed", 1, "--out", scene,
            "--mix", ",".join("%s:%d" % kv for kv in MIX.items())]
    for n in MIX:
        args += ["--template", "%s=%s" % (n, paths[n])]
    call(args)
    s = json.load(open(scene))
    for t in s["templates"]:
        if t["name"] not in TEMPLATES:
            t["distractor"] = True
    json.dump(s, open(scene, "w"), indent=1)
    return scene, paths


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sensors", nargs="+", default=["ideal", "kinect", "realsense", "laser"])
    ap.add_argument("--views", type=int, default=3)
    args = ap.parse_args()
    if not os.path.isdir(os.path.join(SHARED, "ycb")):
        raise SystemExit("../shared/data/ycb is absent: the YCB meshes are needed")
    os.makedirs(WORK, exist_ok=True)
    scene, paths = make_scene(WORK)
    templates = sum([["--template", "%s=%s" % (n, paths[n])] for n in TEMPLATES], [])
    rows = []
    for sensor in args.sensors:
        cloud = os.path.join(WORK, sensor + ".ply")
        scan = [CLI, "scan", scene, "--out", cloud, "--views", args.views, "--normals", "estimated", "--seed", 1,
                "--sensor", sensor, "--json", cloud + ".json"]
        if sensor == "ideal":
            scan += ["--resolution", 256]
        call(scan)
        info = json.load(open(cloud + ".json"))
        out = os.path.join(WORK, sensor + ".out")
        t = time.perf_counter()
        call([CLI, "reconstruct", cloud, *templates, "--out", out, "--no-solids", "--priors-cache", os.path.join(WORK, "priors.bin")])
        secs = time.perf_counter() - t
        ev_path = os.path.join(out, "eval.json")
        call([CLI, "eval", "--truth", scene, "--result", os.path.join(out, "RESULT.json"), "--json", ev_path])
        ev = json.load(open(ev_path))
        on_d = sum(1 for o in json.load(open(scene))["objects"] if o["template"] not in TEMPLATES)
        rows.append((sensor, info["points"], ev, on_d, secs))
        print(sensor, info["points"], "points", "F1 %.2f" % ev["f1"], "%.0f s" % secs, flush=True)
    print("\n| sensor | points | true objects (+ distractors) | found | correct | spurious | precision | recall | F1 | seconds |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for sensor, pts, ev, n_d, secs in rows:
        print("| %s | %d | %d (+%d) | %d | %d | %d | %.2f | %.2f | %.2f | %.0f |" % (
            sensor, pts, ev["true_objects"], n_d, ev["found_objects"], ev["correct"], ev["spurious"], ev["precision"], ev["recall"],
            ev["f1"], secs))
    json.dump([{"sensor": s, "points": p, "eval": e, "distractor_objects": d, "seconds": t} for s, p, e, d, t in rows],
              open(os.path.join(WORK, "summary.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
