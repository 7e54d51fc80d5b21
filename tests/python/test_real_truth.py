"""The real-scan suite's pure pieces (bench/real_scans/real_cases.py): the UWA reference as eval
reads it lands the templates on the real scan, the milk reference, the depth crop, ADD. The
tests that read ../shared/data skip when it is absent."""
import functools
import json
import os
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "bench", "real_scans"))
import real_cases as rc  # noqa: E402


@pytest.fixture
def shared_data():
    """Like conftest's fixture of the same name (absolute path under ../shared/data, skipping when
    absent), here so these numpy-only tests also run with --noconftest before a build exists."""
    def get(relative):
        path = os.path.join(rc.SHARED, relative)
        if not os.path.exists(path):
            pytest.skip("../shared/data/%s is absent (fresh clone without the team's data)" % relative)
        return path
    return get


def case(name):
    return next(c for c in rc.load_cases() if c["name"] == name)


@functools.lru_cache(maxsize=None)
def uwa(shared_root, template):
    """(scene points near the posed template, its vertices, its normals, the reference pose),
    read once for the tests below."""
    scene = rc.read_ply_vertices(os.path.join(shared_root, "uwa", "rs1.ply"))
    objects = {n: (f, m) for n, f, m in rc.uwa_truth(os.path.join(shared_root, "uwa", "truth.json"))}
    path, pose = objects[template]
    fields = rc.read_ply_vertices(path, "x y z nx ny nz")
    p = fields[:, :3] @ pose[:3, :3].T + pose[:3, 3]
    lo, hi = p.min(axis=0) - 0.02, p.max(axis=0) + 0.02
    return NearestPoints(scene[np.all((scene > lo) & (scene < hi), axis=1)]), fields[:, :3], fields[:, 3:], pose


class NearestPoints:
    """Exact nearest-point distances by brute force in small chunks (numpy only: the test
    environment has no scipy)."""

    def __init__(self, points):
        self.points = np.asarray(points, np.float64)
        self.squared = np.einsum("ij,ij->i", self.points, self.points)

    def query(self, queries, chunk=32):
        q = np.asarray(queries, np.float64)
        out = np.empty(len(q))
        for i in range(0, len(q), chunk):
            b = q[i:i + chunk]
            d2 = self.squared[None, :] - 2.0 * b @ self.points.T + np.einsum("ij,ij->i", b, b)[:, None]
            out[i:i + chunk] = np.sqrt(np.maximum(d2.min(axis=1), 0.0))
        return out, None


def front_distances(shared_data, template, shift=(0.0, 0.0, 0.0)):
    """Distances (m) from the template's vertices that face the scanner, placed by the UWA
    reference pose (plus shift), to the nearest point of the real scan. The back of a one-view
    scan is unseen, so only vertices whose normal faces the scanner (at the origin) can land."""
    shared_data("uwa/rs1.ply")
    tree, v, n, pose = uwa(rc.SHARED, template)
    p = v @ pose[:3, :3].T + pose[:3, 3] + np.asarray(shift)
    front = np.einsum("ij,ij->i", n @ pose[:3, :3].T, -p) > 0
    d, _ = tree.query(p[front][::4])
    return d


def test_uwa_truth_puts_the_parasaurolophus_on_the_scan(shared_data):
    d = front_distances(shared_data, "parasaurolophus")
    assert np.median(d) < 0.002, "median %.2f mm" % (1000 * np.median(d))
    # The check tells a right pose from a slightly wrong one: 5 mm off is seen.
    assert np.median(front_distances(shared_data, "parasaurolophus", (0.005, 0, 0))) > 0.002


def test_uwa_truth_puts_the_half_hidden_chef_on_the_scan(shared_data):
    d = front_distances(shared_data, "chef")
    # About half of the chef is behind another figure, so a looser median than the dinosaur's.
    assert np.median(d) < 0.003, "median %.2f mm" % (1000 * np.median(d))


def test_uwa_truth_carries_the_millimeter_scale(shared_data):
    objects = {n: m for n, _, m in rc.uwa_truth(shared_data("uwa/truth.json"))}
    assert rc.pose_scale(objects["parasaurolophus"]) == pytest.approx(0.001, rel=1e-6)
    assert rc.pose_scale(objects["chef"]) == pytest.approx(1.0, rel=1e-6)
    scene = rc.eval_scene(rc.uwa_truth(shared_data("uwa/truth.json")), {"parasaurolophus": "p.ply", "chef": "c.ply"})
    assert [o["template"] for o in scene["objects"]] == ["parasaurolophus", "chef"]
    assert scene["ground"] is None and len(scene["objects"][0]["pose"]) == 16


def test_uwa_truth_rejects_a_scale_other_than_declared(tmp_path, shared_data):
    t = json.load(open(shared_data("uwa/truth.json")))
    t["objects"][0]["template_scale"] = 1.0
    bad = tmp_path / "truth.json"
    bad.write_text(json.dumps(t))
    with pytest.raises(ValueError, match="template_scale"):
        rc.uwa_truth(str(bad))


def test_milk_reference_is_the_identity_of_the_shared_template(shared_data):
    shared_data("pcl/milk.pcd")
    objects, why = rc.read_truth(case("pcl_milk"))
    assert why == "" and len(objects) == 1
    name, path, pose = objects[0]
    assert name == "milk" and os.path.samefile(path, shared_data("pcl/milk.pcd"))
    assert np.array_equal(pose, np.eye(4))


def test_a_missing_reference_is_reported_not_raised():
    c = dict(case("tabletop_000000"), truth="bench/real_scans/truth/no_such_frame.json")
    objects, why = rc.read_truth(c)
    assert objects is None and why.startswith("no reference yet: bench/real_scans/truth/no_such_frame.json")


def test_case_list_is_valid_and_names_existing_shared_files(shared_data):
    shared_data("MANIFEST.md")
    for c in rc.load_cases():
        assert os.path.exists(rc.repo_path(c["scene"])), c["scene"]
        for t in c["templates"]:
            assert os.path.exists(rc.repo_path(t["path"])), t["path"]


def test_crop_keeps_the_header_and_the_near_points(tmp_path):
    src, dst = tmp_path / "in.ply", tmp_path / "out.ply"
    v = np.zeros(4, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("u", "<u2")])
    v["z"] = [0.5, 2.0, np.nan, 1.49]
    v["red"] = [1, 2, 3, 4]
    header = ("ply\nformat binary_little_endian 1.0\ncomment intrinsics fx 1\nelement vertex 4\nproperty float x\n"
              "property float y\nproperty float z\nproperty uchar red\nproperty ushort u\nend_header\n")
    src.write_bytes(header.encode() + v.tobytes())
    assert rc.crop_ply_z(str(src), str(dst), 1.5) == (2, 4)
    out = dst.read_bytes()
    assert b"comment intrinsics fx 1\nelement vertex 2\n" in out
    kept = np.frombuffer(out[out.index(b"end_header\n") + 11:], dtype=v.dtype)
    assert kept["red"].tolist() == [1, 4]
    assert rc.read_ply_vertices(str(dst))[:, 2].tolist() == pytest.approx([0.5, 1.49])


def test_add_error_by_hand():
    ring = np.array([[1.0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])
    eye = np.eye(4)
    half_turn = np.diag([-1.0, -1, 1, 1])
    assert rc.add_error(ring, eye, half_turn) == pytest.approx(2.0)  # ADD sees a turn ADD-S would forgive
    moved = eye.copy()
    moved[:3, 3] = [0, 0.3, 0.4]
    assert rc.add_error(ring, eye, moved) == pytest.approx(0.5)
    # A pose of the template scaled by 0.001 is a pose of the mm file once the scale is inside.
    assert np.allclose(rc.with_scale(moved, 0.001)[:3, :3], 0.001 * np.eye(3))


def test_pose_matrix_rejects_a_shear():
    m = np.eye(4)
    m[0, 1] = 0.1
    with pytest.raises(ValueError, match="not a similarity"):
        rc.pose_matrix(m.reshape(-1))
