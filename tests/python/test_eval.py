"""Scoring poses from Python (core.evaluate, core.detect_symmetries): the strict metric against
closest-point ADD-S on poses whose correctness is known by construction."""
import json
import math

import numpy as np
import pytest

from infermod import core


def box(lo, hi):
    v = np.array([[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]] for i in range(8)],
                 dtype=np.float32)
    f = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2],
                  [2, 4, 6], [1, 3, 5], [3, 7, 5]], dtype=np.int32)
    return v, f


def bumped_box():
    """A box with a small box standing near one corner of its top: no symmetry but the identity."""
    v1, f1 = box((-0.5, -0.4, -0.3), (0.5, 0.4, 0.3))
    v2, f2 = box((0.15, 0.1, 0.3), (0.45, 0.35, 0.5))
    return np.vstack([v1, v2]), np.vstack([f1, f2 + 8])


def write_obj(path, v, f):
    with open(path, "w") as fh:
        fh.writelines("v %r %r %r\n" % tuple(map(float, p)) for p in v)
        fh.writelines("f %d %d %d\n" % tuple(t + 1) for t in f)


def turn_z(deg, center):
    """4x4 pose turning by deg about the z axis through center."""
    a = math.radians(deg)
    r = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    p = np.eye(4)
    p[:3, :3] = r
    p[:3, 3] = np.asarray(center) - r @ np.asarray(center)
    return p


def test_symmetries_of_a_box_and_of_the_bumped_box():
    s = core.detect_symmetries(*box((-0.5, -0.3, -0.15), (0.5, 0.3, 0.15)))
    assert s["rotations"].shape == (4, 3, 3) and not s["continuous"]
    assert np.allclose(s["rotations"][0], np.eye(3))
    b = core.detect_symmetries(*bumped_box())
    assert b["rotations"].shape == (1, 3, 3) and not b["continuous"] and not b["spherical"]
    assert any(t["angle_deg"] == pytest.approx(180) and not t["passed"] for t in b["tests"])


def test_strict_metric_rejects_a_turn_that_add_s_forgives(tmp_path):
    v, f = bumped_box()
    write_obj(tmp_path / "bumped.obj", v, f)
    truth = {"templates": [{"name": "bumped", "path": "bumped.obj"}],
             "objects": [{"template": "bumped", "pose": np.eye(4).ravel().tolist()}]}
    (tmp_path / "scene.json").write_text(json.dumps(truth))
    center = 0.5 * (v.min(axis=0) + v.max(axis=0))
    result = {"objects": [{"template": "bumped", "pose": turn_z(45, center).ravel().tolist(), "score": 1.0}]}
    (tmp_path / "result.json").write_text(json.dumps(result))
    strict = core.evaluate(tmp_path / "scene.json", tmp_path / "result.json")
    lenient = core.evaluate(tmp_path / "scene.json", tmp_path / "result.json", metric="add-s")
    assert strict["metric"] == "strict" and strict["f1"] == 0.0
    assert strict["truth_objects"][0]["outcome"] == "wrong orientation"
    assert lenient["f1"] == 1.0  # the leniency of closest-point ADD-S
    assert strict["truth_objects"][0]["add"] > 0.1 > lenient["truth_objects"][0]["add_s"]
    assert len(strict["recall_mssd"]) == 10
    with pytest.raises(ValueError, match="strict"):
        core.evaluate(tmp_path / "scene.json", tmp_path / "result.json", metric="adds")


def test_mspd_of_a_sideways_shift_in_front_of_a_camera(tmp_path):
    # The bumped box 3 in front of a 640-pixel camera, found shifted sideways by dx: each vertex's
    # image moves by fx dx / z, so MSPD is fx dx / (the nearest vertex's depth), here 8 pixels.
    v, f = bumped_box()
    write_obj(tmp_path / "bumped.obj", v, f)
    pose = np.eye(4)
    pose[:3, 3] = (0.2, -0.1, 3.0)
    fx = 600.0
    dx = 8.0 * (v[:, 2] + 3.0).min() / fx
    found = pose.copy()
    found[0, 3] += dx
    (tmp_path / "scene.json").write_text(json.dumps({"templates": [{"name": "bumped", "path": "bumped.obj"}],
                                                     "objects": [{"template": "bumped", "pose": pose.ravel().tolist()}]}))
    (tmp_path / "result.json").write_text(json.dumps(
        {"objects": [{"template": "bumped", "pose": found.ravel().tolist(), "score": 1.0}]}))
    r = core.evaluate(tmp_path / "scene.json", tmp_path / "result.json", camera=(fx, 610.0, 320.0, 240.0, 640))
    assert r["truth_objects"][0]["mspd"] == pytest.approx(8.0, abs=1e-4)
    assert r["recall_mspd"] == [0.0] + [1.0] * 9 and r["average_recall_mspd"] == pytest.approx(0.9)
    assert "recall_mspd" not in core.evaluate(tmp_path / "scene.json", tmp_path / "result.json")
    with pytest.raises(core.InfermodError, match="camera takes"):
        core.evaluate(tmp_path / "scene.json", tmp_path / "result.json", camera=(0, 1, 2, 3, 640))
