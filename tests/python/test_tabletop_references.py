"""The reference poses of bench/real_scans/truth/tabletop_*.json still sit on the real frames.

For every object of each truth file, the posed template's camera-facing samples that the camera
sees (not hidden by the model itself, nor by something nearer in the frame) must lie close to
the frame's points: median distance to the nearest frame point under MEDIAN_BOUND and at least
WITHIN_5MM of them within 5 mm, and both numbers close to those the truth file records. The bounds and why they are what they are:
docs/real_scans_references.md ("The test"). numpy only; the frames stay in ../shared/data (their
licence forbids copying them into the project), so the test skips without them.
"""
import json
import os
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TRUTH = os.path.join(REPO, "bench", "real_scans", "truth")
sys.path.insert(0, os.path.join(REPO, "bench", "real_scans"))
import tabletop_frame as tf  # noqa: E402  (numpy only)

MEDIAN_BOUND = 0.003  # m, every object
WITHIN_5MM = 0.75  # every object
# and no worse than the numbers the truth file records for the object (measured on 40,000
# samples when the reference was made) by more than these margins: this catches 29 of 30 shifts
# by 5 mm and 22 of 30 turns by 5 degrees of the ten references (bench/real_scans/perturb_check.py)
MEDIAN_MARGIN = 0.0004  # m
WITHIN_MARGIN = 0.03
FRAMES = ["000000", "000002"]


def _cases():
    for key in FRAMES:
        with open(os.path.join(TRUTH, "tabletop_%s.json" % key)) as f:
            doc = json.load(f)
        for i, o in enumerate(doc["objects"]):
            yield pytest.param(key, i, id="%s-%s" % (key, o["template"]))


_frames = {}
_meshes = {}


def _frame(key, shared_data):
    if key not in _frames:
        _frames[key] = tf.read_frame(shared_data("tabletop/tabletop_%s.ply" % key))
    return _frames[key]


@pytest.mark.parametrize("key,index", list(_cases()))
def test_reference_pose_sits_on_the_frame(key, index, shared_data):
    path = os.path.join(TRUTH, "tabletop_%s.json" % key)
    with open(path) as f:
        doc = json.load(f)
    obj = doc["objects"][index]
    template = next(t for t in doc["templates"] if t["name"] == obj["template"])
    mesh_path = os.path.normpath(os.path.join(TRUTH, template["path"]))
    if not os.path.exists(mesh_path):
        pytest.skip("%s is absent (fresh clone without ../shared/data)" % mesh_path)
    frame = _frame(key, shared_data)
    intr = tuple(doc["intrinsics"][k] for k in ("fx", "fy", "cx", "cy"))
    pose = np.asarray(obj["pose"], float).reshape(4, 4)
    if mesh_path not in _meshes:
        verts, faces = tf.read_obj(mesh_path)
        _meshes[mesh_path] = (verts, faces) + tf.sample_mesh(verts, faces, 4000, seed=7)
    verts, faces, samples, normals = _meshes[mesh_path]
    p, facing, self_ok, unocc = tf.visible_samples(frame, intr, pose, verts, faces, samples, normals)
    vis = facing & self_ok & unocc
    assert vis.sum() >= 300, "%s: only %d camera-facing unhidden samples" % (obj["template"], vis.sum())
    d = tf.nearest_frame_distance(frame, intr, p[vis])
    median = float(np.median(d))
    within = float(np.mean(d < 0.005))
    assert median < MEDIAN_BOUND, "%s in %s: median distance %.2f mm to the frame" % (obj["template"], key, 1000 * median)
    assert within >= WITHIN_5MM, "%s in %s: %.2f of the seen samples within 5 mm" % (obj["template"], key, within)
    recorded = obj["measures"]
    assert median < recorded["median_facing_unhidden_to_frame_mm"] / 1000 + MEDIAN_MARGIN, \
        "%s in %s: median %.2f mm, the truth file records %.2f" % (obj["template"], key, 1000 * median,
                                                                   recorded["median_facing_unhidden_to_frame_mm"])
    assert within > recorded["facing_unhidden_within_5mm"] - WITHIN_MARGIN, \
        "%s in %s: %.3f within 5 mm, the truth file records %.3f" % (obj["template"], key, within,
                                                                     recorded["facing_unhidden_within_5mm"])
