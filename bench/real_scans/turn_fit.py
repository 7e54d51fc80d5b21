"""Can a tabletop frame's points rank a found pose against its 180-degree turns? Each turn about
a principal axis of the template (through its sample centroid) is refined by a point-to-plane ICP
onto the frame's points above the table, then scored by the scene-to-model distances of the
points it pairs. A development probe behind BENCHMARKS.md ("The tabletop errors left").

    .venv/bin/python bench/real_scans/turn_fit.py tabletop_000000 potted_meat_can

Needs the suite's crop and infermod's result (bench/out/real_scans/<case>/, written by run.py)
and scipy (requirements-bench.txt)."""
import json
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "build", "addon_stage"))
from infermod import core  # noqa: E402

ABOVE_TABLE = 0.004       # points closer to the table plane are the removed floor
GATES = (0.01, 0.005)     # ICP pair gates (m): a rough one, then the one the ranking reads
ITERATIONS = 30


def template_samples(path, count=60000):
    vertices, faces, _ = core.read_mesh(path)
    v, f = np.asarray(vertices, float), np.asarray(faces)
    points, face = core.sample_surface(v, f, count, iterations=0)[:2]
    normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    normals /= np.linalg.norm(normals, axis=1)[:, None] + 1e-30
    return np.asarray(points, float), normals[np.asarray(face)]


def half_turns(samples):
    """The identity and the 180-degree turns about each principal axis, as 4x4 maps in template
    coordinates."""
    c = samples.mean(0)
    axes = np.linalg.eigh(np.cov((samples - c).T))[1]
    turns = {"as found": np.eye(4)}
    for k in range(3):
        r = 2.0 * np.outer(axes[:, k], axes[:, k]) - np.eye(3)  # a half turn about axis k
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = r, c - r @ c
        turns["turned about axis %d" % k] = t
    return turns


def refine(pose, points, samples, normals, tree, gate):
    for _ in range(ITERATIONS):
        inv = np.linalg.inv(pose)
        q = points @ inv[:3, :3].T + inv[:3, 3]
        lo, hi = samples.min(0) - gate, samples.max(0) + gate
        q = q[np.all((q > lo) & (q < hi), axis=1)]
        d, i = tree.query(q)
        q, i = q[d < gate], i[d < gate]
        n, r = normals[i], np.sum((q - samples[i]) * normals[i], axis=1)
        x = np.linalg.lstsq(np.hstack([np.cross(q, n), n]), -r, rcond=None)[0]
        w = np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])
        u, _, vt = np.linalg.svd(np.eye(3) + w)
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = u @ vt, x[3:]
        pose = pose @ np.linalg.inv(step)
    inv = np.linalg.inv(pose)
    d = tree.query(points @ inv[:3, :3].T + inv[:3, 3])[0]
    return pose, d[d < gate]


def angle_deg(a, b):
    return np.degrees(np.arccos(np.clip((np.trace(a[:3, :3].T @ b[:3, :3]) - 1) / 2, -1, 1)))


def main(case, name):
    truth_dir = os.path.join(REPO, "bench", "real_scans", "truth")
    out = os.path.join(REPO, "bench", "out", "real_scans", case)
    truth = json.load(open(os.path.join(truth_dir, case + ".json")))
    result = json.load(open(os.path.join(out, "infermod", "RESULT.json")))
    path = next(t["path"] for t in truth["templates"] if t["name"] == name)
    samples, normals = template_samples(os.path.normpath(os.path.join(truth_dir, path)))
    tree = cKDTree(samples)
    points = np.asarray(core.read_point_cloud(os.path.join(out, "scene_z1.5.ply")).positions, float)
    plane = truth["table_plane"]
    points = points[points @ np.array(plane["normal"]) + plane["d"] > ABOVE_TABLE]
    reference = next(np.array(o["pose"]).reshape(4, 4) for o in truth["objects"] if o["template"] == name)
    starts = [("reference", reference)]
    for o in result["objects"]:
        if o["template"] == name:
            found = np.array(o["pose"]).reshape(4, 4)
            starts += [("found, " + k, found @ t) for k, t in half_turns(samples).items()]
    for label, pose in starts:
        for gate in GATES:
            pose, d = refine(pose, points, samples, normals, tree, gate)
        print("%-32s pairs %5d  median %.2f mm  rms %.2f mm  within 1 mm %.3f  %5.1f deg from the reference" % (
            label, len(d), 1000 * np.median(d), 1000 * np.sqrt((d ** 2).mean()), (d < 0.001).mean(),
            angle_deg(pose, reference)))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
