"""The binding's normals and clean-up against analytic shapes."""
import numpy as np
import pytest

from infermod import core
from conftest import sphere


def outward_fraction(p, n, center=(0.0, 0.0, 0.0)):
    return float(np.mean(np.einsum("ij,ij->i", n, p - np.asarray(center, dtype=np.float32)) > 0))


def test_sphere_normals_point_outward_by_propagation():
    p, exact = sphere(20000, radius=2.0, center=(1.0, -3.0, 0.5), seed=5)
    n = core.estimate_normals(p, k=16)
    assert n.shape == p.shape and n.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-4)
    assert outward_fraction(p, n, (1.0, -3.0, 0.5)) > 0.99
    # unsigned agreement with the exact normals
    assert np.median(np.abs(np.einsum("ij,ij->i", n, exact))) > 0.999


def test_normals_face_the_scanner():
    rng = np.random.default_rng(2)
    p = np.c_[rng.uniform(-1, 1, (5000, 2)), np.zeros(5000)].astype(np.float32)
    n = core.estimate_normals(p, viewpoint=(0.3, 0.2, -5.0))
    assert np.all(n[:, 2] < -0.999)


def test_progress_callback_sees_progress_and_can_cancel():
    p, _ = sphere(200000, seed=1)
    seen = []
    core.estimate_normals(p, orient="none", progress=lambda f, msg: seen.append((f, msg)))
    assert seen and 0.0 <= min(f for f, _ in seen) and max(f for f, _ in seen) <= 1.0
    with pytest.raises(core.Cancelled):
        core.estimate_normals(p, orient="none", progress=lambda f, msg: False)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_exception_in_progress_callback_cancels_instead_of_crashing():
    p, _ = sphere(200000, seed=1)

    def boom(fraction, message):
        raise ZeroDivisionError("callback bug")

    with pytest.raises(core.Cancelled):
        core.estimate_normals(p, orient="none", progress=boom)


def test_bad_parameters_raise_named_errors():
    p, _ = sphere(100)
    with pytest.raises(core.InfermodError, match="k"):
        core.estimate_normals(p, k=2)
    with pytest.raises(ValueError, match="orient"):
        core.estimate_normals(p, orient="sideways")
    with pytest.raises(core.InfermodError):
        core.estimate_normals(np.zeros((2, 3), np.float32))
    with pytest.raises(core.InfermodError, match="voxel"):
        core.voxel_downsample(p, 0.0)


def test_voxel_downsample_of_a_regular_grid():
    g = np.stack(np.meshgrid(np.arange(10), np.arange(10), np.arange(10), indexing="ij"), -1).reshape(-1, 3)
    p = (g * 0.1 + 0.025).astype(np.float32)  # 1000 points, 0.1 apart, bounding box from 0.025
    # Cells of 0.35 from the box minimum hold grid columns {0..3}, {4,5,6}, {7,8,9} (no point
    # sits on a cell boundary), so each axis gets 3 cells with centroids 0.15, 0.5, 0.8 above it.
    q, n, c = core.voxel_downsample(p, 0.35)
    assert q.shape == (27, 3) and n is None and c is None
    expected = np.array([0.15, 0.5, 0.8]) + 0.025
    for axis in range(3):
        np.testing.assert_allclose(np.unique(np.round(q[:, axis], 4)), expected, atol=1e-5)


def test_statistical_outliers_are_removed():
    rng = np.random.default_rng(4)
    plane = np.c_[rng.uniform(0, 1, (5000, 2)), np.zeros(5000)]
    far = rng.uniform(-10, 10, (50, 3)) + np.array([0, 0, 20])
    keep = core.statistical_inliers(np.r_[plane, far].astype(np.float32))
    assert keep.dtype == np.int32
    assert np.all(np.diff(keep) > 0)
    assert np.sum(keep < 5000) >= 0.99 * 5000
    assert np.sum(keep >= 5000) == 0
