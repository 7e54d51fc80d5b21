"""A small synthetic Reconstruct scene with known ground truth, shared by the binding tests and
the add-on tests (tests/blender/test_reconstruct.py imports this file by path).

Two boxes of different size and proportions (a long flat one and a tall one), each centered on its own origin, three instances
standing apart on the ground z = 0, scanned by ``infermod scan`` (the harness's ray-cast
scanner) from four views. Every box has three different edge lengths, so its pose is known up
to the box's own symmetries (axis flips)."""
import json
import math
import os
import subprocess

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("INFERMOD_CLI") or os.path.join(REPO, "build", "native", "infermod")

#: name -> edge lengths (x, y, z) in meters
BOXES = {"BigBox": (0.20, 0.12, 0.08), "SmallBox": (0.10, 0.06, 0.16)}

#: (template, angle about z in degrees, x, y): the instances on the ground
INSTANCES = [("BigBox", 20.0, -0.18, 0.02), ("SmallBox", -35.0, 0.16, 0.10), ("BigBox", 75.0, 0.10, -0.17)]


def box_mesh(size):
    """Closed, outward-wound box centered on the origin: (vertices (8, 3) float32, faces (12, 3) int32)."""
    h = np.asarray(size, dtype=np.float64) / 2
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64) * h
    # vertex index = 4 * (x > 0) + 2 * (y > 0) + (z > 0); each quad counter-clockwise from outside
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return v.astype(np.float32), np.array(f, dtype=np.int32)


def box_surface_points(size, count, seed):
    """count points spread evenly over the surface of a box centered on the origin (a scan of
    the whole object, without normals)."""
    rng = np.random.default_rng(seed)
    h = np.asarray(size, np.float64) / 2
    areas = np.array([h[1] * h[2], h[1] * h[2], h[0] * h[2], h[0] * h[2], h[0] * h[1], h[0] * h[1]])
    face = rng.choice(6, size=count, p=areas / areas.sum())
    p = rng.uniform(-1, 1, size=(count, 3)) * h
    axis, side = face // 2, np.where(face % 2 == 0, -1.0, 1.0)
    p[np.arange(count), axis] = side * h[axis]
    return p.astype(np.float32)


def truth_poses():
    """[(template, 4x4 pose)] of the instances: rotation about z, resting on z = 0."""
    out = []
    for name, deg, x, y in INSTANCES:
        a = math.radians(deg)
        m = np.eye(4)
        m[:2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
        m[:3, 3] = (x, y, BOXES[name][2] / 2)
        out.append((name, m))
    return out


def diameter(name):
    return float(np.linalg.norm(BOXES[name]))


def write_obj(path, v, f):
    with open(path, "w") as fh:
        fh.writelines("v %.9g %.9g %.9g\n" % tuple(p) for p in v)
        fh.writelines("f %d %d %d\n" % tuple(int(i) + 1 for i in t) for t in f)


def make_scene(folder, resolution=160, views=4, noise=0.0, file_name="cloud.ply"):
    """Writes the templates, SCENE.json and the scanned cloud (with normals; file_name is its
    name, a .pcd single view records its viewpoint) into folder; returns the cloud's path.
    noise > 0: Gaussian noise of that fraction of each box's largest side (the dissertation's
    Example 3), with PCA normals as a real scan's would be. The scanner's report (viewpoints
    among it) is written beside the cloud, as file_name + ".json"."""
    os.makedirs(folder, exist_ok=True)
    templates = []
    for name, size in BOXES.items():
        write_obj(os.path.join(folder, name + ".obj"), *box_mesh(size))
        templates.append({"name": name, "path": name + ".obj"})
    scene = {"format": "infermod-scene", "version": 1, "templates": templates,
             "objects": [{"template": n, "pose": [float(x) for x in m.ravel()]} for n, m in truth_poses()],
             "ground": {"z": 0.0}}
    scene_path = os.path.join(folder, "SCENE.json")
    with open(scene_path, "w") as fh:
        json.dump(scene, fh, indent=1)
    cloud = os.path.join(folder, file_name)
    if not os.path.exists(CLI):
        raise RuntimeError("the infermod CLI is missing at %s: run build_addon.py first" % CLI)
    noisy = ["--noise", str(noise), "--noise-of", "own", "--normals", "estimated"] if noise else []
    subprocess.run([CLI, "scan", scene_path, "--out", cloud, "--views", str(views), "--resolution", str(resolution),
                    "--seed", "3", "--json", cloud + ".json"] + noisy, check=True, capture_output=True)
    return cloud


def match_found(found, truth=None):
    """Pairs each truth instance with the nearest found object of the same template (found:
    [(template, 4x4 pose)]); returns [(truth index, found index or None, translation error /
    diameter, worst axis alignment)]: the alignment is min over axes of |R_found^T R_true|'s
    diagonal, 1 for a pose equal up to the box's axis flips."""
    truth = truth_poses() if truth is None else truth
    out, used = [], set()
    for ti, (name, tm) in enumerate(truth):
        best = None
        for fi, (fname, fm) in enumerate(found):
            if fname != name or fi in used:
                continue
            err = np.linalg.norm(np.asarray(fm)[:3, 3] - tm[:3, 3]) / diameter(name)
            if best is None or err < best[1]:
                best = (fi, err)
        if best is None:
            out.append((ti, None, float("inf"), 0.0))
            continue
        used.add(best[0])
        fm = np.asarray(found[best[0]][1])
        r = fm[:3, :3] / np.cbrt(np.linalg.det(fm[:3, :3]))
        align = float(np.min(np.abs(np.diag(r.T @ tm[:3, :3]))))
        out.append((ti, best[0], float(best[1]), align))
    return out
