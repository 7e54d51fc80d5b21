"""The surface module through the binding: MLS projection and meshing (issue 4)."""
import numpy as np
import pytest

from conftest import sphere
from infermod import core


def noisy_sphere(n, noise, seed=0):
    p, nrm = sphere(n, seed=seed)
    rng = np.random.default_rng(seed + 100)
    return (p + noise * rng.normal(size=p.shape)).astype(np.float32), nrm


def edge_counts(faces):
    """(undirected edge -> number of faces, directed edge -> uses) as two count arrays."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, undirected = np.unique(np.sort(e, axis=1), axis=0, return_counts=True)
    _, directed = np.unique(e, axis=0, return_counts=True)
    return undirected, directed


def signed_volume(v, f):
    a, b, c = (v[f[:, i]].astype(np.float64) for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_mls_project_smooths_noise_onto_the_sphere():
    p, n = noisy_sphere(20000, 0.01)
    q, qn = core.mls_project(p, n)
    assert q.shape == p.shape and q.dtype == np.float32 and qn.shape == p.shape
    before = np.sqrt(np.mean((np.linalg.norm(p, axis=1) - 1) ** 2))
    after = np.sqrt(np.mean((np.linalg.norm(q, axis=1) - 1) ** 2))
    assert before > 0.008
    assert after < 0.3 * before
    radial = q / np.linalg.norm(q, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", qn, radial).min() > 0.99


def test_mls_project_queries_on_a_plane():
    g = np.stack(np.meshgrid(np.arange(30) * 0.1, np.arange(30) * 0.1), -1).reshape(-1, 2)
    p = np.c_[g, np.zeros(len(g))].astype(np.float32)
    n = np.tile(np.float32([0, 0, 1]), (len(p), 1))
    q = np.float32([[1.5, 1.5, 0.05], [1.2, 1.7, -0.08]])
    out, out_n = core.mls_project(p, n, queries=q)
    np.testing.assert_allclose(out[:, 2], 0.0, atol=1e-4)
    np.testing.assert_allclose(out[:, :2], q[:, :2], atol=1e-4)
    np.testing.assert_allclose(out_n, [[0, 0, 1], [0, 0, 1]], atol=1e-5)


def test_mesh_from_samples_sphere_is_closed_outward_and_accurate():
    p, n = noisy_sphere(20000, 0.01)
    m = core.mesh_from_samples(p, n)
    v, f = m
    assert v.dtype == np.float32 and f.dtype == np.int32
    undirected, directed = edge_counts(f)
    assert (undirected == 2).all(), "every edge must lie in exactly two faces"
    assert (directed == 1).all(), "neighboring faces must wind consistently"
    volume = signed_volume(v, f)
    assert volume == pytest.approx(4.0 / 3.0 * np.pi, rel=0.01)
    assert np.abs(np.linalg.norm(v, axis=1) - 1).max() < 0.01
    assert m.components == 1 and m.components_removed == 0
    assert set(m.seconds) == {"projection", "grid", "meshing", "cleanup", "total"}
    assert m.voxel_size == pytest.approx(1.5 * m.spacing, rel=1e-5)


def test_mesh_from_samples_is_deterministic_and_respects_options():
    p, n = noisy_sphere(6000, 0.005, seed=3)
    a = core.mesh_from_samples(p, n, voxel_size=0.05)
    b = core.mesh_from_samples(p, n, voxel_size=0.05)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    assert a.voxel_size == pytest.approx(0.05)
    coarse = core.mesh_from_samples(p, n, voxel_size=0.05, adaptivity=0.05)
    assert len(coarse.faces) < len(a.faces)


def test_bunny_samples_give_a_closed_mesh(shared_data):
    v0, f0, _ = core.read_mesh(shared_data("bunny/bunny_lowres.obj"))
    rng = np.random.default_rng(1)
    a, b, c = (v0[f0[:, i]].astype(np.float64) for i in range(3))
    cr = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cr, axis=1)
    face = rng.choice(len(f0), size=30000, p=area / area.sum())
    r1, r2 = rng.uniform(size=(2, 30000))
    flip = r1 + r2 > 1
    r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
    p = (a[face] + r1[:, None] * (b - a)[face] + r2[:, None] * (c - a)[face]).astype(np.float32)
    n = (cr / np.linalg.norm(cr, axis=1, keepdims=True))[face].astype(np.float32)
    v, f = core.mesh_from_samples(p, n)
    undirected, directed = edge_counts(f)
    assert (undirected == 2).all() and (directed == 1).all()
    assert signed_volume(v, f) == pytest.approx(signed_volume(v0, f0), rel=0.02)


def test_degenerate_input_raises_clear_errors():
    p, n = noisy_sphere(100, 0.0)
    with pytest.raises(core.InfermodError, match="at least 10 samples"):
        core.mesh_from_samples(p[:5], n[:5])
    line = np.c_[np.arange(40), 2 * np.arange(40), np.zeros(40)].astype(np.float32)
    with pytest.raises(core.InfermodError, match="lie on one line"):
        core.mls_project(line, np.tile(np.float32([0, 0, 1]), (40, 1)))
    zero = n.copy()
    zero[7] = 0
    with pytest.raises(core.InfermodError, match="normal 7 is zero"):
        core.mesh_from_samples(p, zero)
    bad = p.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="points row 3 is NaN"):
        core.mesh_from_samples(bad, n)
    with pytest.raises(ValueError, match="normals has 99 rows"):
        core.mls_project(p, n[:99])
    with pytest.raises(core.InfermodError, match="adaptivity must be in"):
        core.mesh_from_samples(p, n, adaptivity=3.0)


def test_progress_reports_stages_and_cancels():
    p, n = noisy_sphere(3000, 0.0)
    seen = []
    core.mesh_from_samples(p, n, progress=lambda f, msg: seen.append((f, msg)))
    assert seen and seen[-1][0] == 1.0
    assert {"MLS projection", "signed distance grid", "meshing"} <= {m for _, m in seen}
    assert all(b[0] >= a[0] for a, b in zip(seen, seen[1:]))
    with pytest.raises(core.Cancelled):
        core.mesh_from_samples(p, n, progress=lambda f, msg: False)
