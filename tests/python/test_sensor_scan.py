"""`infermod scan --sensor` and core.scan(sensor=...) end to end: the ideal sensor hits the
surfaces and adds the noise asked for, a device view is written as an organized PCD with its viewpoint, and a distractor is
scanned but not in the truth."""
import hashlib
import json
import os
import subprocess

import numpy as np
import pytest

import box_scene

CLI = box_scene.CLI

if not os.path.exists(CLI):
    pytest.skip("the infermod CLI is missing at %s: run `python3 build_addon.py` first" % CLI, allow_module_level=True)


def sha256(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def box_distances(points):
    """Each point's distance to the nearest box of the scene or to its ground (z = 0), and
    whether a box is the nearest."""
    d_box = np.full(len(points), np.inf)
    for name, pose in box_scene.truth_poses():
        local = (points - pose[:3, 3]) @ pose[:3, :3]
        q = np.abs(local) - np.asarray(box_scene.BOXES[name]) / 2
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        d_box = np.minimum(d_box, np.abs(outside + np.minimum(q.max(axis=1), 0.0)))
    d_ground = np.abs(points[:, 2])
    return np.minimum(d_box, d_ground), d_box < d_ground


def test_ideal_sensor_hits_the_surfaces_and_adds_the_noise_asked_for(tmp_path):
    # (Until this revision: sha256 digests of these scans by the CLI at 09538fd. The bytes differ
    # between an Intel Xeon and an AMD EPYC, whose ray casts round their last bits apart.)
    from infermod import core
    exact = core.read_point_cloud(box_scene.make_scene(str(tmp_path / "b"), resolution=96, views=1, file_name="cloud.pcd"))
    d, _ = box_distances(np.asarray(exact.positions, np.float64))
    assert len(d) > 2000 and d.max() < 1e-5, "an exact hit off the surfaces: %.3g" % d.max()
    a = box_scene.make_scene(str(tmp_path / "a"), resolution=96, views=3, noise=0.01)
    noisy = np.asarray(core.read_point_cloud(a).positions, np.float64)
    d, on_box = box_distances(noisy)
    # 1% of each box's largest side: 2 mm on the big boxes, 1.6 mm on the small one. The
    # distance to the nearest surface folds the Gaussian (median 0.674 sigma) and is smaller
    # near edges.
    high = on_box & (noisy[:, 2] > 0.02)
    assert 0.0008 < np.median(d[high]) < 0.0015, np.median(d[high])
    again = str(tmp_path / "again.ply")
    subprocess.run([CLI, "scan", str(tmp_path / "a" / "SCENE.json"), "--out", again, "--views", "3", "--resolution", "96",
                    "--seed", "3", "--noise", "0.01", "--noise-of", "own", "--normals", "estimated", "--sensor", "ideal"],
                   check=True, capture_output=True)
    assert sha256(again) == sha256(a), "--sensor ideal is not the scan without --sensor"


def test_kinect_view_is_an_organized_pcd_with_its_viewpoint(tmp_path):
    from infermod import core
    box_scene.make_scene(str(tmp_path), resolution=16, views=1)
    cloud = str(tmp_path / "kinect.pcd")
    # The boxes span about 0.45 m: 4 bounding radii put the Kinect about 0.9 m away.
    subprocess.run([CLI, "scan", str(tmp_path / "SCENE.json"), "--out", cloud, "--views", "1", "--distance", "4",
                    "--sensor", "kinect", "--json", cloud + ".json"], check=True, capture_output=True)
    info = json.load(open(cloud + ".json"))
    c = core.read_point_cloud(cloud)
    assert (c.width, c.height) == (640, 480)
    assert len(c) + c.dropped_invalid == 640 * 480
    assert len(c) == info["points"] < info["hits"]
    np.testing.assert_allclose(c.viewpoint, info["viewpoints"][0], rtol=1e-6)
    assert info["images"][0]["focal_px"] == pytest.approx(580, rel=1e-6)
    labels = np.loadtxt(cloud[:-4] + ".labels.txt", dtype=int, comments="#")
    assert len(labels) == len(c)
    # Each point lies on its pixel's ray: the camera looks along R's third column.
    d = c.positions - np.asarray(c.viewpoint)
    q = info["images"][0]["orientation_wxyz"]
    w, x, y, z = q
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    assert (d @ R[:, 2] > 0.5).all()  # in front of the camera and beyond the Kinect's 0.5 m


def test_python_scan_with_a_sensor_returns_image_grids(tmp_path):
    from infermod import core
    v, f = box_scene.box_mesh((0.2, 0.12, 0.08))
    s = core.scan([(v + np.float32([0, 0, 0.04]), f)], sensor="realsense", views=1, distance=6)
    im = s.images[0]
    assert im["positions"].shape == (480, 848, 3) and im["instance"].shape == (480, 848)
    got = np.isfinite(im["positions"][..., 0])
    assert got.sum() == len(s.positions)
    assert (im["instance"][~got] == -2).all()
    assert set(np.unique(s.instance)) == {-1, 0}
    with pytest.raises(ValueError, match="sensor must be one of"):
        core.scan([(v, f)], sensor="kinect2")
    with pytest.raises(core.InfermodError, match="noise"):
        core.scan([(v, f)], sensor="kinect", noise=0.01)


def test_a_find_on_a_distractor_counts_as_false(tmp_path):
    box_scene.make_scene(str(tmp_path), resolution=16, views=1)
    s = json.load(open(tmp_path / "SCENE.json"))
    # SmallBox becomes a distractor: scanned, but not in the truth.
    for t in s["templates"]:
        if t["name"] == "SmallBox":
            t["distractor"] = True
    json.dump(s, open(tmp_path / "SCENE.json", "w"))
    subprocess.run([CLI, "scan", str(tmp_path / "SCENE.json"), "--out", str(tmp_path / "c.ply"), "--resolution", "64"],
                   check=True, capture_output=True)
    labels = np.loadtxt(tmp_path / "c.labels.txt", dtype=int, comments="#")
    small = [i for i, o in enumerate(s["objects"]) if o["template"] == "SmallBox"]
    assert np.isin(labels[:, 0], small).sum() > 100  # the distractor is scanned
    result = tmp_path / "result.json"
    # Every object found exactly; the result names the distractor's mesh, as the truth no longer does.
    result.write_text(json.dumps({"objects": [dict(o, score=1.0) for o in s["objects"]],
                                  "templates": [{"name": "SmallBox", "path": str(tmp_path / "SmallBox.obj")}]}))
    subprocess.run([CLI, "eval", "--truth", str(tmp_path / "SCENE.json"), "--result", str(result), "--json", str(tmp_path / "e.json")],
                   check=True, capture_output=True)
    e = json.load(open(tmp_path / "e.json"))
    assert e["true_objects"] == len(s["objects"]) - len(small)
    assert e["correct"] == e["true_objects"] and e["recall"] == 1.0
    assert e["precision"] == pytest.approx(e["true_objects"] / len(s["objects"]))
