"""Template analysis through the binding: priors, weights, graph and the cached library (issue 3)."""
import os

import numpy as np
import pytest

from infermod import core


def cube(k=3):
    """The unit cube, each side a k x k grid of quads, wound counter-clockwise from outside."""
    verts, faces = [], []
    for axis in range(3):
        u, w = (axis + 1) % 3, (axis + 2) % 3
        for side in (0.0, 1.0):
            base = len(verts)
            for i in range(k + 1):
                for j in range(k + 1):
                    p = [0.0, 0.0, 0.0]
                    p[axis], p[u], p[w] = side, i / k, j / k
                    verts.append(p)
            for i in range(k):
                for j in range(k):
                    a, b = base + i * (k + 1) + j, base + (i + 1) * (k + 1) + j
                    quad = [(a, b, b + 1), (a, b + 1, a + 1)]
                    for t in quad:
                        n = np.cross(np.subtract(verts[t[1]], verts[t[0]]), np.subtract(verts[t[2]], verts[t[0]]))
                        outward = (1 if side else -1) * n[axis]
                        faces.append(t if outward > 0 else (t[0], t[2], t[1]))
    return np.array(verts, np.float32), np.array(faces, np.int32)


def uv_sphere(rings=16, segments=32):
    v = [(0, 0, 1)]
    for i in range(1, rings):
        th = np.pi * i / rings
        for j in range(segments):
            ph = 2 * np.pi * j / segments
            v.append((np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)))
    v.append((0, 0, -1))
    f = []
    ring = lambda i, j: 1 + (i - 1) * segments + j % segments
    for j in range(segments):
        f.append((0, ring(1, j), ring(1, j + 1)))
        f.append((len(v) - 1, ring(rings - 1, j + 1), ring(rings - 1, j)))
        for i in range(1, rings - 1):
            f.append((ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)))
            f.append((ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)))
    return np.array(v, np.float32), np.array(f, np.int32)


SMALL = dict(samples=120, subsamples=30, occlusion_rays=32)


def test_analyze_shapes_and_dtypes():
    v, f = cube()
    p = core.analyze(v, f, **SMALL)
    s = len(p)
    assert s == 120
    assert p.samples.shape == (s, 3) and p.samples.dtype == np.float32
    assert p.normals.shape == (s, 3)
    assert p.signatures.shape == (s, 55) and p.signatures.dtype == np.float64
    assert p.frames.shape == (s, 4, 4)
    assert p.patch_offsets.shape == (s + 1,) and p.patch_offsets[-1] == len(p.patch_faces)
    assert p.subsamples.shape == (30 * s, 3)
    assert p.patch_subsamples(7).shape == (30, 3)
    assert p.edges.shape[1] == 2 and p.edges.dtype == np.int32
    assert np.all(p.edges[:, 0] < p.edges[:, 1])
    assert p.edge_relative.shape == (len(p.edges), 4, 4)
    assert np.isclose(p.delta, 0.05 * np.sqrt(3), rtol=1e-6)
    assert set(p.timings) >= {"sampling", "patches", "subsampling", "signatures", "features", "occlusion", "graph", "total"}
    # Samples lie on the cube's surface.
    on_side = np.isclose(p.samples, 0, atol=1e-6) | np.isclose(p.samples, 1, atol=1e-6)
    assert on_side.any(axis=1).all()
    assert (p.samples >= -1e-6).all() and (p.samples <= 1 + 1e-6).all()


def test_frames_map_subsamples_to_canonical_position_and_edges_chain_frames():
    v, f = uv_sphere()
    p = core.analyze(v, f, delta=0.4, **SMALL)
    for i in (0, 17, 99):
        sub = p.patch_subsamples(i).astype(np.float64)
        x = sub @ p.frames[i][:3, :3].T + p.frames[i][:3, 3]
        assert np.abs(x.mean(axis=0)).max() < 1e-6
        assert np.isclose(np.abs(x[:, 0]).max(), 1.0, atol=1e-6)
        # The signature's first moments (m100, m010, m001) vanish, m200 is the first axis' spread.
        assert np.abs(p.signatures[i, :3]).max() < 1e-6
        assert np.isclose(p.signatures[i, 3], np.mean(x[:, 0] ** 2), rtol=1e-5)
    for e in range(0, len(p.edges), 37):
        i, j = p.edges[e]
        assert np.allclose(p.edge_relative[e] @ p.frames[i], p.frames[j], atol=1e-8)
        assert np.allclose(p.edge_offsets[e], p.samples[j].astype(np.float64) - p.samples[i], atol=1e-6)
    nodes, dist = p.ring(5)
    neighbors = set(p.edges[p.edges[:, 0] == 5, 1]) | set(p.edges[p.edges[:, 1] == 5, 0])
    assert set(nodes[dist == 1]) == neighbors
    assert set(dist) <= {1, 2}


def test_signature_invariant_under_similarity():
    v, f = uv_sphere()
    v = v * np.array([1.0, 0.7, 0.4], np.float32) + 0.1 * np.sin(3 * v[:, [1, 2, 0]])
    p = core.analyze(v, f, delta_fraction=0.15, **SMALL)
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    scale, shift = 2.5, np.array([4.0, -1.0, 7.0])
    for i in range(0, len(p), 10):
        sub = p.patch_subsamples(i).astype(np.float64)
        moved = scale * sub @ q.T + shift
        # Canonical frame computed independently in numpy (the core's sign rule: positive skew).
        c = moved - moved.mean(axis=0)
        w, vec = np.linalg.eigh(c.T @ c / len(c))
        axes = vec[:, ::-1].T
        for k in range(2):
            y = c @ axes[k]
            if np.mean(y ** 3) < 0:
                axes[k] *= -1
        axes[2] = np.cross(axes[0], axes[1])
        x = c @ axes.T
        x /= np.abs(x[:, 0]).max()
        m = [np.mean(x[:, 0] ** a * x[:, 1] ** b * x[:, 2] ** (o - a - b))
             for o in range(1, 6) for a in range(o, -1, -1) for b in range(o - a, -1, -1)]
        assert np.linalg.norm(np.array(m) - p.signatures[i]) <= 1e-5 * np.linalg.norm(p.signatures[i])


def test_weights_cube_and_sphere():
    v, f = cube(4)
    p = core.analyze(v, f, delta=0.3, samples=250, subsamples=20, occlusion_rays=32)
    corners = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], np.float32)
    dc = np.linalg.norm(p.samples[:, None, :] - corners[None], axis=2).min(axis=1)
    assert dc[np.argmax(p.feature_weights)] < 0.3
    assert p.feature_weights.max() == 1.0
    assert p.feature_weights[dc > 0.45].max() < p.feature_weights[np.argmin(dc)]
    # Cube faces see the outside only; every weight is positive and below 1.
    assert (p.occlusion_weights > 0).all() and (p.occlusion_weights < 1).all()
    vs, fs = uv_sphere()
    ps = core.analyze(vs, fs, **SMALL)
    assert (ps.feature_weights == 1.0).all()


def test_defaults_params_and_errors():
    d = core.analysis_defaults()
    assert (d.alpha, d.omega, d.feature_angle, d.delta_fraction, d.max_ring) == (95.0, 5, 45.0, 0.05, 2)
    v, f = cube(1)
    p1 = core.analyze(v, f, core.AnalysisParams(samples=40, subsamples=10, occlusion_rays=8, seed=4))
    p2 = core.analyze(v, f, {"samples": 40, "subsamples": 10, "occlusion_rays": 8}, seed=4)
    assert np.array_equal(p1.samples, p2.samples)
    with pytest.raises(ValueError, match="faces"):
        core.analyze(v, f[:, :2])
    with pytest.raises(ValueError, match="names vertex"):
        core.analyze(v, f + 100)
    with pytest.raises(ValueError, match="vertices"):
        core.analyze(v[:, :2], f)
    with pytest.raises(core.InfermodError, match="alpha"):
        core.analyze(v, f, alpha=0.0)
    with pytest.raises(core.InfermodError, match="empty"):
        core.analyze(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32))
    with pytest.raises(core.InfermodError, match="zero surface area"):
        core.analyze(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], np.float32), np.array([[0, 1, 2]]))
    with pytest.raises(TypeError):
        core.analyze(v, f, bogus=1)
    tiny = core.analyze(v, f, delta=50.0, samples=10, subsamples=10, occlusion_rays=8)
    assert tiny.delta_clamped and np.isclose(tiny.delta, np.sqrt(3), rtol=1e-6)


def test_progress_and_cancel():
    v, f = uv_sphere()
    seen = []
    core.analyze(v, f, progress=lambda fr, msg: seen.append((fr, msg)), **SMALL)
    assert seen and seen[-1][0] == 1.0
    assert all(0.0 <= fr <= 1.0 for fr, _ in seen)
    with pytest.raises(core.Cancelled):
        core.analyze(v, f, progress=lambda fr, msg: fr < 0.3, **SMALL)


def test_cached_library_reuses_and_rebuilds(tmp_path):
    v, f = cube(2)
    path = str(tmp_path / "lib.priors")
    a, reused, problem = core.analyze_cached(path, "cube", v, f, **SMALL)
    assert not reused and problem == ""
    b, reused, problem = core.analyze_cached(path, "cube", v, f, **SMALL)
    assert reused and np.array_equal(a.signatures, b.signatures)
    _, reused, _ = core.analyze_cached(path, "cube", v, f, **{**SMALL, "alpha": 80.0})
    assert not reused
    lib = core.read_prior_library(path)
    assert list(lib) == ["cube"] and lib["cube"].options["alpha"] == 80.0
    data = bytearray(open(path, "rb").read())
    data[len(data) // 2] ^= 0xFF
    open(path, "wb").write(bytes(data))
    with pytest.raises(core.InfermodError, match="corrupt|truncated|inconsistent"):
        core.read_prior_library(path)
    c, reused, problem = core.analyze_cached(path, "cube", v, f, **SMALL)
    assert not reused and problem
    assert np.array_equal(c.signatures, a.signatures)
    assert list(core.read_prior_library(path)) == ["cube"]


def test_bunny(shared_data):
    v, f, _ = core.read_mesh(shared_data("bunny/bunny_lowres.obj"))
    p = core.analyze(v, f, samples=300, subsamples=40, occlusion_rays=64, delta_fraction=0.08)
    ends = np.concatenate([p.edges[:, 0], p.edges[:, 1]])
    assert len(np.unique(ends)) == len(p)  # no isolated node
    assert 0.0 < p.occlusion_weights.mean() < 1.0
    assert p.occlusion_weights.max() > 0.6  # the outside of the bunny sees the sky, whichever way it is wound
