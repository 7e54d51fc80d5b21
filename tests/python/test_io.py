"""The binding's file I/O: round trips, real files, and clear errors for bad input."""
import numpy as np
import pytest

from infermod import core
from conftest import sphere


@pytest.mark.parametrize("name,ascii", [("c.ply", False), ("c.ply", True), ("c.pcd", False), ("c.pcd", True), ("c.xyz", True)])
def test_round_trip_keeps_positions_normals_and_colors(tmp_path, name, ascii):
    p, n = sphere(500, seed=3)
    colors = np.random.default_rng(1).integers(0, 256, size=(500, 3)).astype(np.float32) / 255.0
    path = str(tmp_path / name)
    core.write_point_cloud(path, p, n, colors, ascii=ascii)
    c = core.read_point_cloud(path)
    assert len(c) == 500
    np.testing.assert_allclose(c.positions, p, atol=1e-5)
    np.testing.assert_allclose(c.normals, n, atol=1e-5)
    # colors travel as 8-bit values in every format
    np.testing.assert_allclose(c.colors, colors, atol=0.5 / 255 + 1e-6)
    assert c.positions.dtype == np.float32 and c.positions.flags.c_contiguous


def test_cloud_without_optional_channels_reports_none(tmp_path):
    p, _ = sphere(50)
    path = str(tmp_path / "plain.ply")
    core.write_point_cloud(path, p)
    c = core.read_point_cloud(path)
    assert c.normals is None and c.colors is None and c.faces is None
    assert c.format == "ply binary_little_endian"
    assert list(c.fields) == ["x", "y", "z"]


def test_missing_file_names_it(tmp_path):
    with pytest.raises(core.InfermodError, match="nope.ply"):
        core.read_point_cloud(str(tmp_path / "nope.ply"))


def test_truncated_binary_ply_is_an_error_not_a_short_cloud(tmp_path):
    p, _ = sphere(1000)
    path = tmp_path / "t.ply"
    core.write_point_cloud(str(path), p)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 100])
    with pytest.raises(core.InfermodError, match="t.ply"):
        core.read_point_cloud(str(path))


def test_garbage_file_is_an_error(tmp_path):
    path = tmp_path / "junk.pcd"
    path.write_bytes(b"\x00\x01garbage that is not a PCD header\n" * 10)
    with pytest.raises(core.InfermodError, match="junk.pcd"):
        core.read_point_cloud(str(path))


def test_nan_in_text_file_is_an_error_naming_the_line(tmp_path):
    path = tmp_path / "nan.xyz"
    path.write_text("0 0 0\n1 1 1\n2 nan 2\n")
    with pytest.raises(core.InfermodError, match=r"(line 3|:3\b)"):
        core.read_point_cloud(str(path))


def test_unknown_extension_is_an_error(tmp_path):
    path = tmp_path / "cloud.las"
    path.write_bytes(b"LASF")
    with pytest.raises(core.InfermodError, match="las"):
        core.read_point_cloud(str(path))


def test_bad_arrays_are_rejected_before_the_native_call(tmp_path):
    with pytest.raises(ValueError, match="positions must have shape"):
        core.write_point_cloud(str(tmp_path / "x.ply"), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="normals has 3 rows"):
        core.write_point_cloud(str(tmp_path / "x.ply"), np.zeros((4, 3)), np.zeros((3, 3)))
    bad = np.zeros((4, 3))
    bad[2, 1] = np.inf
    with pytest.raises(ValueError, match="row 2"):
        core.write_point_cloud(str(tmp_path / "x.ply"), bad)


def test_real_kinect_scene_binary_compressed(shared_data):
    c = core.read_point_cloud(shared_data("pcl/milk_cartoon_all_small_clorox.pcd"))
    assert c.format == "pcd binary_compressed"
    assert (c.width, c.height) == (640, 480)
    assert len(c) == 241407
    assert c.dropped_invalid == 640 * 480 - 241407
    assert c.colors is not None and np.isfinite(c.positions).all()


def test_real_milk_carton_scan(shared_data):
    c = core.read_point_cloud(shared_data("pcl/milk.pcd"))
    assert len(c) == 13704
    assert c.viewpoint == (0.0, 0.0, 0.0)


def test_raw_bunny_range_scan(shared_data):
    path = shared_data("bunny/bun000_scan.ply")
    with open(path, "rb") as f:
        header = f.read(2000).split(b"end_header")[0].decode("ascii", "replace")
    expected = int(next(line.split()[2] for line in header.splitlines() if line.startswith("element vertex")))
    assert len(core.read_point_cloud(path)) == expected


def test_template_mesh(shared_data):
    v, f, _ = core.read_mesh(shared_data("bunny/bunny_lowres.obj"))
    assert v.shape == (1839, 3) and f.shape == (3674, 3)
    assert f.dtype == np.int32 and f.min() >= 0 and f.max() < 1839
