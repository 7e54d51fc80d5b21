"""How sharply the check of tests/python/test_tabletop_references.py tells a reference pose from a
slightly wrong one: each reference is moved by 5 mm along the camera's x, y and z axes and turned
by 5 degrees about three axes through the template's center, and the test's two numbers (median
distance of the camera-facing unhidden samples to the nearest frame point, share within 5 mm) are
printed for each. numpy only.

    .venv/bin/python bench/real_scans/perturb_check.py
"""
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import tabletop_frame as tf  # noqa: E402
from make_references import rotation_about  # noqa: E402


def numbers(frame, intr, pose, mesh):
    verts, faces, s, n = mesh
    p, facing, self_ok, unocc = tf.visible_samples(frame, intr, pose, verts, faces, s, n)
    d = tf.nearest_frame_distance(frame, intr, p[facing & self_ok & unocc])
    return 1000 * float(np.median(d)), float(np.mean(d < 0.005))


def main():
    truth = os.path.join(HERE, "truth")
    for key in ("000000", "000002"):
        doc = json.load(open(os.path.join(truth, "tabletop_%s.json" % key)))
        frame = tf.read_frame(os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "data", "tabletop",
                                                            "tabletop_%s.ply" % key)))
        intr = tuple(doc["intrinsics"][k] for k in ("fx", "fy", "cx", "cy"))
        paths = {t["name"]: os.path.normpath(os.path.join(truth, t["path"])) for t in doc["templates"]}
        for o in doc["objects"]:
            verts, faces = tf.read_obj(paths[o["template"]])
            mesh = (verts, faces) + tf.sample_mesh(verts, faces, 4000, seed=7)
            pose = np.asarray(o["pose"]).reshape(4, 4)
            center = tf.transform(pose, (0.5 * (verts.min(0) + verts.max(0)))[None])[0]
            row = ["%.2f/%.2f" % numbers(frame, intr, pose, mesh)]
            for axis in np.eye(3):
                q = pose.copy()
                q[:3, 3] += 0.005 * axis
                row.append("%.2f/%.2f" % numbers(frame, intr, q, mesh))
            for axis in np.eye(3):
                R = rotation_about(axis, np.radians(5))
                q = pose.copy()
                q[:3, :3] = R @ pose[:3, :3]
                q[:3, 3] = R @ (pose[:3, 3] - center) + center
                row.append("%.2f/%.2f" % numbers(frame, intr, q, mesh))
            print(key, "%-16s" % o["template"], " ".join(row), flush=True)


if __name__ == "__main__":
    print("frame object           reference  +5mm_x  +5mm_y  +5mm_z  5deg_x  5deg_y  5deg_z  (median mm / share within 5 mm)")
    main()
