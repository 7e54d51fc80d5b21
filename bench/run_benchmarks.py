"""Benchmark harness: builds the scene suite modelled on the dissertation's Table 1 and Table 2,
scans it with `infermod scan`, runs the peers (Open3D) on exactly the same clouds in the same
run, evaluates everything with `infermod eval`, and writes bench/out/harness.md and PNG plots.

    .venv/bin/python bench/run_benchmarks.py --quick      # a few minutes on 2 cores
    .venv/bin/python bench/run_benchmarks.py              # the full suite (adds ~650k and ~5M points)

infermod's rows come from `infermod reconstruct` on the same clouds (template analysis cached in
OUT/harness/priors.bin; its first-run time is reported apart), scored by the same `infermod eval`.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

from common import OUT, REPO, git_revision, machine, open3d_or_none

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
YCB = ["CrackerBox", "MustardBottle", "PowerDrill", "TomatoSoupCan", "PottedMeatCan", "Banana", "MasterChefCan",
       "GelatinBox"]


# --- terminal progress ---------------------------------------------------------------------------

class Bar:
    """One-line progress bar on stderr: tasks done of total and the current task."""

    def __init__(self, total):
        self.total, self.done, self.start = total, 0, time.perf_counter()

    def show(self, task):
        width = 30
        filled = int(width * self.done / max(1, self.total))
        sys.stderr.write("\r[%s%s] %d/%d %5.0f s  %-60s" % ("#" * filled, "." * (width - filled), self.done, self.total,
                                                           time.perf_counter() - self.start, task[:60]))
        sys.stderr.flush()

    def step(self, task):
        self.done += 1
        self.show(task)

    def close(self):
        sys.stderr.write("\n")


# --- templates -----------------------------------------------------------------------------------

def write_obj(path, vertices, faces):
    with open(path, "w") as f:
        for v in vertices:
            f.write("v %.9g %.9g %.9g\n" % tuple(v))
        for t in faces:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def prism(profile, depth):
    """Closed, outward-wound mesh of a simple polygon profile (x, z), counter-clockwise, extruded along y from
    -depth/2 to depth/2; the caps are fanned from vertex 0, which must see every other vertex."""
    n = len(profile)
    v = [(x, -depth / 2, z) for x, z in profile] + [(x, depth / 2, z) for x, z in profile]
    f = []
    for i in range(n):
        j = (i + 1) % n
        f += [(i, j, n + j), (i, n + j, n + i)]
    for i in range(1, n - 1):
        f.append((0, i + 1, i))            # y = -depth/2 cap, facing -y
        f.append((n, n + i, n + i + 1))    # y = +depth/2 cap, facing +y
    # a counter-clockwise (x, z) profile extruded along +y winds the faces inward: flip them
    return np.array(v), np.array(f)[:, ::-1]


def make_templates(folder, with_shared=True):
    """The similar-but-different pair of Example 2: a box and the same box with a notch cut out
    of one top edge (both 0.20 x 0.12 x 0.08 m); with_shared, also the bunny scaled to YCB size
    and the YCB meshes from ../shared/data."""
    os.makedirs(folder, exist_ok=True)
    a, h, d = 0.20, 0.08, 0.12
    box = [(-a / 2, 0), (a / 2, 0), (a / 2, h), (-a / 2, h)]
    # the notch (0.06 wide, 0.04 deep) at the +x top edge; vertex 0 is its concave corner, which
    # sees every other vertex, so the caps can be fanned from it
    notched = [(a / 2 - 0.06, h - 0.04), (a / 2 - 0.06, h), (-a / 2, h), (-a / 2, 0), (a / 2, 0), (a / 2, h - 0.04)]
    paths = {}
    for name, prof in [("Box", box), ("NotchedBox", notched)]:
        v, f = prism(prof, d)
        paths[name] = os.path.join(folder, name + ".obj")
        write_obj(paths[name], v, f)
    if not with_shared:
        return paths
    # the low-resolution watertight bunny scaled to YCB size (about 0.15 m)
    src = os.path.join(SHARED, "bunny", "bunny_lowres.obj")
    vs, fs = [], []
    for line in open(src):
        p = line.split()
        if p and p[0] == "v":
            vs.append([float(x) * 0.015 for x in p[1:4]])
        elif p and p[0] == "f":
            fs.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    paths["Bunny"] = os.path.join(folder, "Bunny.obj")
    write_obj(paths["Bunny"], vs, fs)
    for n in YCB:
        paths[n] = os.path.join(SHARED, "ycb", "Ycb%s.obj" % n)
    return paths


# --- infermod CLI --------------------------------------------------------------------------------

class Cli:
    def __init__(self, exe):
        self.exe = exe

    def run(self, *args):
        r = subprocess.run([self.exe] + [str(a) for a in args], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError("infermod %s failed:\n%s" % (" ".join(map(str, args)), r.stderr))
        return r.stdout

    def pile(self, out, templates, count, mix=None, seed=1):
        """Writes SCENE.json; returns the wall seconds of `infermod pile`."""
        args = ["pile", "--count", count, "--seed", seed, "--out", out]
        for n, p in templates.items():
            args += ["--template", "%s=%s" % (n, p)]
        if mix:
            args += ["--mix", ",".join("%s:%s" % kv for kv in mix.items())]
        t = time.perf_counter()
        self.run(*args)
        return time.perf_counter() - t


    def scan(self, scene, out, views=5, resolution=200, noise=0.0, noise_of="own", keep=1.0, seed=1, viewpoints=None):
        args = ["scan", scene, "--out", out, "--resolution", resolution, "--noise", noise, "--noise-of", noise_of, "--keep", keep,
                "--normals", "estimated", "--seed", seed, "--json", out + ".json"]
        args += ["--viewpoints", viewpoints] if viewpoints else ["--views", views]
        t = time.perf_counter()
        self.run(*args)
        info = json.load(open(out + ".json"))
        info["wall_seconds"] = time.perf_counter() - t
        labels = np.loadtxt(out[:-4] + ".labels.txt", dtype=np.int32, comments="#", ndmin=2)
        info["object_points"] = int(np.sum(labels[:, 0] >= 0))
        info["seen_objects"] = sorted(int(i) for i in set(labels[:, 0].tolist()) if i >= 0)  # instances with scan points
        return info

    def reconstruct(self, cloud, templates, out_dir, cache, solids=True, viewpoint=None):
        """Runs `infermod reconstruct`; returns (wall seconds, RESULT.json as a dict). viewpoint:
        the scanner position of a single-view cloud (a PLY records none)."""
        args = ["reconstruct", cloud, "--out", out_dir, "--priors-cache", cache]
        if viewpoint is not None:
            args += ["--viewpoint", ",".join("%.9g" % x for x in viewpoint)]
        for n, p in templates.items():
            args += ["--template", "%s=%s" % (n, p)]
        if not solids:
            args.append("--no-solids")
        t = time.perf_counter()
        self.run(*args)
        secs = time.perf_counter() - t
        return secs, json.load(open(os.path.join(out_dir, "RESULT.json")))

    def eval(self, truth, result, out_json):
        self.run("eval", "--truth", truth, "--result", result, "--json", out_json)
        return json.load(open(out_json))


def blender_pile(out, templates, count, seed=1):
    """Settles the pile with Blender rigid bodies (bench/blender_pile_scene.py); returns
    (wall seconds, the script's summary dict)."""
    cmd = ["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
           os.path.join(REPO, "bench", "blender_pile_scene.py"), "--", "--count", str(count), "--seed", str(seed),
           "--out", out] + sum([["--template", "%s=%s" % kv] for kv in templates.items()], [])
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    secs = time.perf_counter() - t
    if r.returncode != 0 or not os.path.exists(out):
        raise RuntimeError("blender pile failed (%d):\n%s\n%s" % (r.returncode, r.stdout[-3000:], r.stderr[-3000:]))
    summary = json.load(open(out)).get("settle", {})
    return secs, summary


# --- peers (Open3D) ------------------------------------------------------------------------------

def o3d_remove_ground(o3d, pc, scale, any_direction=False):
    """Drop the dominant plane (the ground) the way an Open3D user would: RANSAC plane fit.
    any_direction: accept a plane of any tilt (a table seen by a camera), not only z-up."""
    model, inliers = pc.segment_plane(distance_threshold=0.004 * scale, ransac_n=3, num_iterations=1000)
    if len(inliers) > 0.15 * len(pc.points) and (any_direction or abs(model[2]) > 0.9):
        return pc.select_by_index(inliers, invert=True)
    return pc


def o3d_features(o3d, pc, voxel):
    down = pc.voxel_down_sample(voxel)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
    fpfh = o3d.pipelines.registration.compute_fpfh_feature(down, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
    return down, fpfh


def peer_recognition(o3d, cloud_path, templates, voxel, max_failures=2, min_fitness=0.3, max_per_template=8,
                     ransac_iterations=50000, model_clouds=None, ground_any_direction=False, ground_scale=None):
    """Open3D FPFH + RANSAC global registration + point-to-plane ICP, iterated per template with
    removal of the matched scene points. Returns (objects, seconds).

    templates: name -> mesh path, sampled with 20000 points. model_clouds: name -> an Open3D
    point cloud used as the model instead (a point template, or one already scaled to the
    cloud's units). ground_any_direction: remove the dominant plane whatever its tilt (camera
    frames); ground_scale: the length its 0.4% tolerance is of (default the cloud's diagonal)."""
    reg = o3d.pipelines.registration
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    o3d.utility.random.seed(1)
    t0 = time.perf_counter()
    scene = o3d.io.read_point_cloud(cloud_path, remove_nan_points=True, remove_infinite_points=True)
    ext = ground_scale or np.linalg.norm(scene.get_axis_aligned_bounding_box().get_extent())
    scene = o3d_remove_ground(o3d, scene, ext, ground_any_direction)
    models = {}
    for name, path in templates.items():
        mesh = o3d.io.read_triangle_mesh(path)
        pts = mesh.sample_points_uniformly(20000, use_triangle_normal=True)
        models[name] = (pts,) + o3d_features(o3d, pts, voxel)
    for name, pts in (model_clouds or {}).items():
        models[name] = (pts,) + o3d_features(o3d, pts, voxel)
    found = []
    remaining = scene
    for name, (dense, down, fpfh) in models.items():
        failures, hits = 0, 0
        while failures < max_failures and hits < max_per_template and len(remaining.points) > 50:
            sdown, sfpfh = o3d_features(o3d, remaining, voxel)
            if len(sdown.points) < 20:
                break
            ransac = reg.registration_ransac_based_on_feature_matching(
                down, sdown, fpfh, sfpfh, True, 1.5 * voxel, reg.TransformationEstimationPointToPoint(False), 3,
                [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(1.5 * voxel)],
                reg.RANSACConvergenceCriteria(ransac_iterations, 0.999))
            icp = reg.registration_icp(down, sdown, voxel, ransac.transformation, reg.TransformationEstimationPointToPlane())
            if icp.fitness < min_fitness:
                failures += 1
                continue
            pose = np.asarray(icp.transformation)
            found.append({"template": name, "pose": pose.reshape(-1).tolist(), "score": float(icp.fitness)})
            hits += 1
            posed = o3d.geometry.PointCloud(dense)
            posed.transform(pose)
            d = np.asarray(remaining.compute_point_cloud_distance(posed))
            remaining = remaining.select_by_index(np.nonzero(d > 1.5 * voxel)[0])
    return found, time.perf_counter() - t0


def peer_surfaces(o3d, cloud_path, folder, depth):
    """Open3D screened Poisson (depth) and ball pivoting on the ground-removed cloud; returns
    {method: (mesh path, seconds)}."""
    out = {}
    pc = o3d.io.read_point_cloud(cloud_path)
    ext = np.linalg.norm(pc.get_axis_aligned_bounding_box().get_extent())
    t = time.perf_counter()
    pc = o3d_remove_ground(o3d, pc, ext)
    t_ground = time.perf_counter() - t
    t = time.perf_counter()
    mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pc, depth=depth)
    path = os.path.join(folder, "poisson%d.ply" % depth)
    o3d.io.write_triangle_mesh(path, mesh)
    out["Open3D Poisson depth %d" % depth] = (path, time.perf_counter() - t + t_ground)
    t = time.perf_counter()
    spacing = float(np.mean(pc.compute_nearest_neighbor_distance()))
    radii = o3d.utility.DoubleVector([1.5 * spacing, 3 * spacing, 6 * spacing])
    mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(pc, radii)
    path = os.path.join(folder, "bpa.ply")
    o3d.io.write_triangle_mesh(path, mesh)
    out["Open3D ball pivoting"] = (path, time.perf_counter() - t + t_ground)
    return out


def write_result(path, method, objects, seconds, scene_mesh=None):
    r = {"format": "infermod-result", "version": 1, "method": method, "seconds": seconds, "objects": objects}
    if scene_mesh:
        r["scene_mesh"] = os.path.relpath(scene_mesh, os.path.dirname(path))
    json.dump(r, open(path, "w"), indent=1)


# --- the suite -----------------------------------------------------------------------------------

def suite(quick):
    """(name, templates, count, mix, scan kwargs, reuse-scene-of) per Table 1 row."""
    ycb = {n: None for n in YCB}
    n1 = 12 if quick else 24
    res = 150 if quick else 260
    rows = [
        ("1 mixed clutter", ycb, n1, None, dict(views=5, resolution=res), None),
        ("2 similar but different", {"Box": None, "NotchedBox": None}, 8 if quick else 16, None, dict(views=5, resolution=res), None),
        # sigma 5% of the largest dimension of the object each point lies on (the dissertation's
        # Example 3), and the stricter 5% of the largest object's for every point
        ("3 noise 5%", None, None, None, dict(views=5, resolution=res, noise=0.05, noise_of="own"), "1 mixed clutter"),
        ("3b noise 5% of the largest object", None, None, None, dict(views=5, resolution=res, noise=0.05, noise_of="largest"),
         "1 mixed clutter"),
        ("4 single view", None, None, None, dict(views=1, resolution=int(res * 1.6)), "1 mixed clutter"),
        ("5 bunny in a heap", dict(ycb, Bunny=None), 12 if quick else 21, dict({n: 1 if quick else 2.5 for n in YCB}, Bunny=1),
         dict(views=5, resolution=res), None),
    ]
    if not quick:
        # resolutions chosen for the labeled sizes: 700 gave 1.55M points for scene 6 (and 1900 would give about
        # 15M for scene 7, by the same hit rate)
        rows.append(("6 large (~650k)", ycb, 60, None, dict(views=6, resolution=450), None))
        rows.append(("7 very large (~5M)", ycb, 120, None, dict(views=8, resolution=1100), None))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small scenes, a few minutes on 2 cores")
    ap.add_argument("--infermod", default=None, help="the infermod CLI (default build/native/infermod)")
    ap.add_argument("--out", default=OUT)
    ap.add_argument("--blender-pile", action="store_true", help="settle scene 1 with Blender rigid bodies instead of `infermod pile`")
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--report-only", action="store_true", help="rewrite harness.md and the plots from the last run's "
                    "measurements (OUT/harness/measured.json)")
    ap.add_argument("--max-peer-points", type=int, default=1000000,
                    help="skip the Open3D peers on clouds with more points than this (0: no limit); every skip is "
                         "listed in the tables with its reason (default 1000000)")
    args = ap.parse_args()

    exe = args.infermod or os.environ.get("INFERMOD_CLI") or os.path.join(REPO, "build", "native", "infermod")
    if not os.path.exists(exe):
        sys.exit("the infermod CLI is missing at %s: run `python3 build_addon.py` or pass --infermod" % exe)
    if not os.path.isdir(SHARED):
        sys.exit("../shared/data is absent: the suite needs the YCB meshes and the bunny")
    cli = Cli(exe)
    if args.report_only:
        m = json.load(open(os.path.join(args.out, "harness", "measured.json")))
        write_report(args, exe, m["results"], m["dens"], m["surf"], m["real"], m["peers"])
        print(open(os.path.join(args.out, "harness.md")).read())
        return
    o3d = None if args.no_peers else open3d_or_none()
    work = os.path.join(args.out, "harness")
    os.makedirs(work, exist_ok=True)
    templates = make_templates(os.path.join(work, "templates"))
    rows = suite(args.quick)
    densities = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125]
    depth = 8 if args.quick else 9
    surface_rows = {"1 mixed clutter", "2 similar but different", "5 bunny in a heap"} | ({"6 large (~650k)"} if not args.quick else set())
    bar = Bar(len(rows) * 3 + len(densities) * 2 + len(surface_rows) * 2 + 2)
    cache = os.path.join(work, "priors.bin")
    if os.path.exists(cache):
        os.remove(cache)  # the first scene measures analysis from scratch
    bar.show("starting")

    def peer_skip(points):
        """None when the peers run on a cloud of this size, else the reason they do not."""
        if not o3d or not args.max_peer_points or points <= args.max_peer_points:
            return None
        return skip_reason(points, None, args.max_peer_points, results)

    scenes, results = {}, []
    for name, tset, count, mix, scan_kw, reuse in rows:
        key = name.split()[0]
        folder = os.path.join(work, "scene" + key)
        os.makedirs(folder, exist_ok=True)
        scene_path = os.path.join(folder, "scene.json")
        pile_s, pile_by, settle = None, "infermod pile", None
        if reuse:
            shutil.copy(scenes[reuse]["scene"], scene_path)
            tpaths = scenes[reuse]["templates"]
            pile_by = "scene %s's" % reuse.split()[0]
        else:
            tpaths = {n: templates[n] for n in tset}
            if args.blender_pile and key == "1":
                bar.show("%s: settling in Blender" % name)
                pile_s, settle = blender_pile(scene_path, tpaths, count)
                pile_by = "Blender rigid bodies"
                # the truth must evaluate as perfect against itself
                ident = os.path.join(folder, "result_truth.json")
                truth = json.load(open(scene_path))
                write_result(ident, "truth", [{"template": o["template"], "pose": o["pose"]} for o in truth["objects"]], 0.0)
                ev = cli.eval(scene_path, ident, os.path.join(folder, "eval_truth.json"))
                settle["identity_f1"] = ev["f1"]
                if ev["f1"] != 1.0:
                    raise RuntimeError("the Blender SCENE.json does not evaluate against itself as F1 = 1: %s" % ev["f1"])
            else:
                pile_s = cli.pile(scene_path, tpaths, count, mix)
        bar.step("%s: scene" % name)
        cloud = os.path.join(folder, "cloud.ply")
        info = cli.scan(scene_path, cloud, **scan_kw)
        scenes[name] = {"scene": scene_path, "templates": tpaths, "cloud": cloud, "info": info, "count": len(json.load(open(scene_path))["objects"])}
        bar.step("%s: scanned %d points" % (name, info["points"]))
        row = {"scene": name, "objects": scenes[name]["count"], "templates": len(tpaths), "points": info["points"],
               "object_points": info["object_points"], "views": len(info["viewpoints"]), "noise": scan_kw.get("noise", 0.0),
               "noise_of": scan_kw.get("noise_of", "own"),
               "scan_s": info["wall_seconds"], "pile_s": pile_s, "pile_by": pile_by, "settle": settle}
        row["peer_skipped"] = peer_skip(info["points"])
        if o3d and not row["peer_skipped"]:
            found, secs = peer_recognition(o3d, cloud, tpaths, 0.006)
            rp = os.path.join(folder, "result_open3d.json")
            write_result(rp, "Open3D FPFH+RANSAC+ICP", found, secs)
            row["peer"] = cli.eval(scene_path, rp, os.path.join(folder, "eval_open3d.json"))
            row["peer_s"] = secs
        bar.step("%s: peer recognition" % name)
        # A single view's scanner position is known to the harness, as a depth camera's is to its driver.
        viewpoint = info["viewpoints"][0] if len(info["viewpoints"]) == 1 else None
        row.update(run_infermod(cli, scene_path, cloud, tpaths, os.path.join(folder, "infermod"), work, viewpoint=viewpoint))
        row["seen"] = info["seen_objects"]
        results.append(row)

    # Table 2: density series on scene 1's scan.
    dens = []
    s1 = scenes["1 mixed clutter"]
    for keep in densities:
        folder = os.path.join(work, "density")
        os.makedirs(folder, exist_ok=True)
        cloud = os.path.join(folder, "cloud_%g.ply" % keep)
        info = cli.scan(s1["scene"], cloud, views=5, resolution=rows[0][4]["resolution"], keep=keep)
        bar.step("density %g: scanned" % keep)
        row = {"keep": keep, "points": info["points"]}
        if o3d:
            found, secs = peer_recognition(o3d, cloud, s1["templates"], 0.006)
            rp = os.path.join(folder, "result_open3d_%g.json" % keep)
            write_result(rp, "Open3D FPFH+RANSAC+ICP", found, secs)
            row["peer"] = cli.eval(s1["scene"], rp, os.path.join(folder, "eval_open3d_%g.json" % keep))
            row["peer_s"] = secs
        bar.step("density %g: peer" % keep)
        row.update(run_infermod(cli, s1["scene"], cloud, s1["templates"], os.path.join(folder, "infermod_%g" % keep), work,
                                solids=False))
        dens.append(row)

    # Surfaces: Poisson and ball pivoting on the same clouds.
    surf = []
    for name in [r[0] for r in rows if r[0] in surface_rows]:
        sc = scenes[name]
        folder = os.path.dirname(sc["cloud"])
        skip = peer_skip(sc["info"]["points"])
        if skip:
            for method in ("Open3D Poisson depth %d" % depth, "Open3D ball pivoting"):
                surf.append({"scene": name, "method": method, "points": sc["info"]["points"], "skipped": skip})
                bar.step("%s: %s skipped" % (name, method))
        elif o3d:
            for method, (mesh, secs) in peer_surfaces(o3d, sc["cloud"], folder, depth).items():
                rp = os.path.join(folder, "result_%s.json" % method.split()[1].lower())
                write_result(rp, method, [], secs, scene_mesh=mesh)
                ev = cli.eval(sc["scene"], rp, rp[:-5] + "_eval.json")
                surf.append({"scene": name, "method": method, "points": sc["info"]["points"], "seconds": secs,
                             "surface": ev["scene_surface"]})
                bar.step("%s: %s" % (name, method))
        else:
            bar.step(name)
            bar.step(name)

    # A real scan with a known object: the raw bunny scan bun000 lies in the frame of bun_zipper.
    real = None
    folder = os.path.join(work, "real_bunny")
    os.makedirs(folder, exist_ok=True)
    truth = os.path.join(folder, "scene.json")
    json.dump({"templates": [{"name": "bunny", "path": os.path.join(SHARED, "bunny", "bun_zipper.ply")}],
               "objects": [{"template": "bunny", "pose": np.eye(4).reshape(-1).tolist()}], "ground": None}, open(truth, "w"))
    if o3d:
        cloud = os.path.join(SHARED, "bunny", "bun000_scan.ply")
        pc = o3d.io.read_point_cloud(cloud)
        found, secs = peer_recognition(o3d, cloud, {"bunny": os.path.join(SHARED, "bunny", "bun_zipper.ply")}, 0.004,
                                       max_per_template=1)
        rp = os.path.join(folder, "result_open3d.json")
        write_result(rp, "Open3D FPFH+RANSAC+ICP", found, secs)
        real = {"points": len(pc.points), "peer_s": secs, "peer": cli.eval(truth, rp, os.path.join(folder, "eval.json"))}
    cloud = os.path.join(SHARED, "bunny", "bun000_scan.ply")
    real = real or {"points": 40256}
    real.update(run_infermod(cli, truth, cloud, {"bunny": os.path.join(SHARED, "bunny", "bun_zipper.ply")},
                             os.path.join(folder, "infermod"), work))
    bar.step("real bunny scan")

    # everything measured, so that the report can be rewritten without re-running (--report-only)
    json.dump({"results": results, "dens": dens, "surf": surf, "real": real, "peers": o3d is not None},
              open(os.path.join(work, "measured.json"), "w"), indent=1)
    write_report(args, exe, results, dens, surf, real, o3d is not None)
    bar.step("report")
    bar.close()
    print(open(os.path.join(args.out, "harness.md")).read())


def run_infermod(cli, scene, cloud, templates, folder, work, solids=True, viewpoint=None):
    """infermod reconstruct + eval on one cloud: a dict of the measurements for the report."""
    out = folder
    secs, res = cli.reconstruct(cloud, templates, out, os.path.join(work, "priors.bin"), solids=solids, viewpoint=viewpoint)
    ev = cli.eval(scene, os.path.join(out, "RESULT.json"), os.path.join(out, "eval.json"))
    found_by = [o.get("found_by", "patches") for o in res["objects"]]
    return {"infermod": ev, "infermod_s": secs, "infermod_timings": res["timings_s"], "infermod_stats": res["stats"],
            "infermod_found_by": "%d / %d" % (found_by.count("patches"), found_by.count("point pairs"))}


def seen_f1(ev, seen):
    """F1 with the truth objects the scan holds no point of left out (an object nobody could see
    cannot be recognized); found objects count as before."""
    matched = {f["truth"] for f in ev["found"] if f["outcome"] == "correct"}
    tp = len(matched)
    fp = ev["found_objects"] - tp
    fn = len(set(seen) | matched) - tp
    return 2.0 * tp / (2.0 * tp + fp + fn) if tp else 0.0


def found_by_counts(out, r):
    """'patches / point pairs': how many of infermod's objects on a scene each search found."""
    if "infermod_found_by" in r:
        return r["infermod_found_by"]
    path = os.path.join(out, "harness", "scene" + r["scene"].split()[0], "infermod", "RESULT.json")
    if not os.path.exists(path):
        return "-"
    found_by = [o.get("found_by", "patches") for o in json.load(open(path))["objects"]]
    return "%d / %d" % (found_by.count("patches"), found_by.count("point pairs"))


def skip_reason(points, objects, limit, results):
    """Why the peers did not run on a cloud, with the time they would take estimated from the
    largest cloud they did run on (linear in points, and linear in objects: Open3D's FPFH/RANSAC
    cost follows the voxel-downsampled cloud, i.e. the scene's surface area, more than the points)."""
    why = "skipped: %d points > --max-peer-points %d" % (points, limit)
    done = [r for r in results if "peer_s" in r]
    if done:
        big = max(done, key=lambda r: r["points"])
        why += " (Open3D took %.0f s on %s, %d points" % (big["peer_s"], big["scene"], big["points"])
        why += "; estimate %.0f s linear in points" % (big["peer_s"] * points / big["points"])
        if objects:
            why += ", %.0f s linear in objects" % (big["peer_s"] * objects / big["objects"])
        why += ")"
    return why


# --- report --------------------------------------------------------------------------------------

def fmt_rec(ev):
    e = ev["errors"]
    return "%d/%d | %d | %.2f | %.2f | %.2f | %d | %d | %d" % (
        ev["correct"], ev["true_objects"], ev["found_objects"], ev["precision"], ev["recall"], ev["f1"],
        e["wrong_template"], e["wrong_orientation"], e["missed"])


def write_report(args, exe, results, dens, surf, real, peers):
    out = args.out
    cmd = "python bench/run_benchmarks.py" + (" --quick" if args.quick else "") + (" --blender-pile" if args.blender_pile else "")
    cmd += " --max-peer-points %d" % args.max_peer_points
    cmd += (" --out %s" % args.out) if os.path.abspath(args.out) != os.path.abspath(OUT) else ""
    L = ["# Benchmark harness results", "",
         "Machine: %s  " % machine(), "Revision: %s; command: `%s`; infermod CLI: `%s`." % (git_revision(), cmd, os.path.relpath(exe, REPO)), "",
         "%scenes are generated by `infermod pile` (height-map heap, not physically settled) and scanned by " % (
             "With `--blender-pile`, scene 1 (and scenes 3 and 4 and the density series, which reuse it) is instead "
             "a physically settled pile (`bench/blender_pile_scene.py`: Blender rigid bodies dropped into a bin, "
             "the bin walls lifted away, simulated until every object is at rest or the frame limit). The other s"
             if args.blender_pile else "S"),
         "`infermod scan` (Embree first-hit rays, PCA normals oriented to the scanner, ground plane included). "
         "Every method below ran on exactly these clouds in this run, and was scored by `infermod eval` "
         "(correct = ADD-S below 10% of the object's diameter).", "",
         "## Scenes (Table 1 model)", "",
         "`pile s` and `scan s` are the wall seconds of `infermod pile` (or of the whole Blender run) and of "
         "`infermod scan` (ray casting, normals, writing the cloud and labels), on a shared machine.", "",
         "`noise sigma` is a fraction of the largest dimension of the object each point lies on (`own`, the "
         "dissertation's Example 3; ground points take the median object's) or of the largest object, for every "
         "point (`largest`).", "",
         "| scene | objects | templates | pile by | pile s | points | on objects | views | noise sigma | scan s |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        L.append("| %s | %d | %d | %s | %s | %d | %d | %d | %s | %.2f |" % (
            r["scene"], r["objects"], r["templates"], r["pile_by"], "%.2f" % r["pile_s"] if r["pile_s"] is not None else "-",
            r["points"], r["object_points"], r["views"],
            "%.0f%% %s" % (100 * r["noise"], r.get("noise_of", "largest")) if r["noise"] else "0", r["scan_s"]))
    for r in results:
        st = r.get("settle")
        if st:
            L += ["", "Blender pile (%s): %d objects, %d at rest and %d still moving (speed above %.3g m/s or %.3g rad/s) "
                  "after %d frames at %d fps (limit %d); bin of %.3g m x %.3g m lifted away by frame %d; heap footprint "
                  "%.3g m x %.3g m, height %.3g m, %d objects resting on others rather than the ground, the most "
                  "isolated object's nearest neighbor (centers) %.2f mean diameters away; the SCENE.json evaluated "
                  "against itself gives F1 = %.2f." % (
                      r["scene"], st["objects"], st["objects"] - st["moving"], st["moving"], st["rest_speed"],
                      st["rest_angular"], st["frames"], st["fps"], st["max_frames"], st["bin"][0], st["bin"][1],
                      st["bin_removed_frame"], st["footprint"][0], st["footprint"][1], st["height"], st["stacked"],
                      st["most_isolated_nn_diameters"], st["identity_f1"])]
    L += ["", "## Recognition", "",
          "| scene | method | seconds | correct | found | precision | recall | F1 | wrong template | wrong orientation | missed |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        if "peer" in r:
            L.append("| %s | Open3D FPFH+RANSAC+ICP | %.1f | %s |" % (r["scene"], r["peer_s"], fmt_rec(r["peer"])))
        elif r.get("peer_skipped"):
            why = skip_reason(r["points"], r["objects"], args.max_peer_points, results)
            L.append("| %s | Open3D FPFH+RANSAC+ICP | %s |" % (r["scene"], " | ".join([why] + ["-"] * 8)))
        L.append("| %s | infermod | %.1f | %s |" % (r["scene"], r["infermod_s"], fmt_rec(r["infermod"])))
    for r in results:
        unseen = r["objects"] - len(r.get("seen", range(r["objects"])))
        if unseen > 0:
            L += ["", "%s: the scan holds no point of %d of its %d objects; over the %d it does, F1 is %.2f for infermod%s." % (
                r["scene"], unseen, r["objects"], r["objects"] - unseen, seen_f1(r["infermod"], r["seen"]),
                " and %.2f for Open3D" % seen_f1(r["peer"], r["seen"]) if "peer" in r else "")]
    L += ["", "infermod's seconds are the whole `infermod reconstruct` run (read, template analysis or cache load, "
          "tolerance calibration, recognition, solids, writing). Stages:", "",
          "| scene | analysis s | calibration s | search s | structure s | competition s | sweep s | solids s | total s | seeds | hypotheses | found by patches / point pairs | stop |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        t, st = r["infermod_timings"], r["infermod_stats"]
        L.append("| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d | %d | %s | %s |" % (
            r["scene"], t["analysis"], t["calibration"], t["search"], t["structure"], t.get("challenge", 0.0), t.get("sweep", 0.0),
            t["solids"], t["total"], st["seeds"], st["hypotheses"], found_by_counts(args.out, r), st["stop_reason"]))
    L += ["", "The first scene's analysis column is template analysis from scratch; later scenes load the cache.", ""]
    L += ["", "## Density series (Table 2 model; scene 1 thinned at random)", "",
          "| kept | points | method | seconds | correct | found | precision | recall | F1 | wrong template | wrong orientation | missed |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in dens:
        if "peer" in d:
            L.append("| %.5g%% | %d | Open3D | %.1f | %s |" % (100 * d["keep"], d["points"], d["peer_s"], fmt_rec(d["peer"])))
        L.append("| %.5g%% | %d | infermod | %.1f | %s |" % (100 * d["keep"], d["points"], d["infermod_s"], fmt_rec(d["infermod"])))
    L += ["", "## Surfaces (whole-scene meshes from the ground-removed cloud)", "",
          "Chamfer, accuracy (surface to truth) and completeness (truth to surface) are % of the mean object "
          "diameter; coverage is the fraction of the true surfaces within 5% of a diameter of the mesh; "
          "an object is separated when one mesh component holds most of its surface and little else.", "",
          "| scene | method | points | seconds | watertight | components | separated | Chamfer % | accuracy % | completeness % | coverage |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in surf:
        if "skipped" in s:
            L.append("| %s | %s | %d | %s |" % (s["scene"], s["method"], s["points"], " | ".join([s["skipped"]] + ["-"] * 7)))
            continue
        m = s["surface"]
        L.append("| %s | %s | %d | %.1f | %s | %d | %d/%d | %.2f | %.2f | %.2f | %.2f |" % (
            s["scene"], s["method"], s["points"], s["seconds"], "yes" if m["topology"]["watertight"] else "no",
            m["topology"]["components"], m["objects_separated"], m["objects"], m["chamfer_percent"], m["accuracy_percent"],
            m["completeness_percent"], m["coverage"]))
    L += ["", "## infermod solids (one closed mesh per object found)", "",
          "Chamfer is each found object's mesh against its true posed template, % of its diameter (mean over objects "
          "with a matched truth); overlap is the volume shared between reconstructed objects over their true volume.", "",
          "| scene | objects with a mesh | watertight | one component | self-intersecting | mean Chamfer % | overlap % |",
          "|---|---|---|---|---|---|---|"]
    for r in results:
        ms = r["infermod"].get("meshes", [])
        if not ms:
            continue
        ch = [m["chamfer_percent"] for m in ms if m["chamfer_percent"] >= 0]
        L.append("| %s | %d | %d | %d | %d | %s | %.2f |" % (
            r["scene"], len(ms), sum(m["topology"]["watertight"] for m in ms), sum(m["topology"]["components"] == 1 for m in ms),
            sum(m["self_intersections"] > 0 for m in ms), "%.2f" % (sum(ch) / len(ch)) if ch else "-",
            100 * r["infermod"]["interpenetration"]["fraction"]))
    if real and "infermod" in real:
        L += ["", "## Real scan with a known object", "",
              "`bunny/bun000_scan.ply` (%d points, raw range scan) against the `bun_zipper.ply` template; the scan "
              "lies in the mesh's frame, so the true pose is the identity." % real["points"], "",
              "| method | seconds | correct | found | precision | recall | F1 | wrong template | wrong orientation | missed |",
              "|---|---|---|---|---|---|---|---|---|---|",
              ("| Open3D FPFH+RANSAC+ICP | %.1f | %s |" % (real["peer_s"], fmt_rec(real["peer"]))) if "peer" in real else "",
              "| infermod | %.1f | %s |" % (real["infermod_s"], fmt_rec(real["infermod"]))]
        ms = real["infermod"].get("meshes", [])
        if ms:
            L += ["", "infermod's bunny solid: %s, %d component(s), Chamfer %.2f%% of the diameter against bun_zipper; pose "
                  "error %.2f degrees, %.2f%% of the diameter." % (
                      "watertight" if ms[0]["topology"]["watertight"] else "NOT watertight", ms[0]["topology"]["components"],
                      ms[0]["chamfer_percent"], real["infermod"]["mean_rotation_error_deg"],
                      100 * real["infermod"]["mean_translation_error"])]
    if not peers:
        L += ["", "Open3D is not installed in this interpreter: the peer columns are absent."]
    L += ["", "Plots: `time_vs_points.png`, `f1_vs_density.png`.", ""]
    open(os.path.join(out, "harness.md"), "w").write("\n".join(L))
    plots(out, results, dens, surf)


def plots(out, results, dens, surf):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    pts = [(r["points"], r["peer_s"]) for r in results if "peer_s" in r]
    if pts:
        ax.loglog(*zip(*sorted(pts)), "o-", label="Open3D FPFH+RANSAC+ICP (recognition)")
    for method in sorted({s["method"] for s in surf if "seconds" in s}):
        p = sorted((s["points"], s["seconds"]) for s in surf if s["method"] == method and "seconds" in s)
        ax.loglog(*zip(*p), "s--", label=method)
    p = sorted((r["points"], r["infermod_s"]) for r in results if "infermod_s" in r)
    if p:
        ax.loglog(*zip(*p), "D-", label="infermod reconstruct (recognition + solids)")
    p = sorted((r["points"], r["scan_s"]) for r in results)
    ax.loglog(*zip(*p), "^:", label="infermod scan (synthetic scanner)")
    skipped = [r for r in results if r.get("peer_skipped")]
    if skipped:
        ax.annotate("Open3D recognition skipped on: %s (see the table)" % ", ".join(r["scene"] for r in skipped),
                    xy=(0.02, 0.02), xycoords="axes fraction", fontsize=7)
    ax.set_xlabel("points in the cloud")
    ax.set_ylabel("seconds")
    ax.set_title("Time vs points")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "time_vs_points.png"), dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    d = [(100 * x["keep"], x["peer"]["f1"]) for x in dens if "peer" in x]
    if d:
        ax.semilogx(*zip(*d), "o-", label="Open3D FPFH+RANSAC+ICP")
    d = [(100 * x["keep"], x["infermod"]["f1"]) for x in dens if "infermod" in x]
    if d:
        ax.semilogx(*zip(*d), "D-", label="infermod")
    ax.set_xlabel("points kept (%)")
    ax.set_ylabel("F1 (ADD-S < 10% diameter)")
    ax.set_ylim(0, 1.05)
    ax.set_title("F1 vs density, scene 1")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "f1_vs_density.png"), dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
