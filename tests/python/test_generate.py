"""Generate through the binding (issue 7): numpy in, numpy out, errors as exceptions."""
import os
import sys

import numpy as np
import pytest

from infermod import core

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "blend_examples"))
from generate_templates import lattice_box  # noqa: E402


def block():
    v, f = lattice_box((2.0, 1.0, 1.0), (8, 4, 4))
    repeat = np.flatnonzero((v[:, 0] >= 0.5 - 1e-5) & (v[:, 0] <= 1.5 + 1e-5))
    return v, f, core.Annotations(repeat=repeat.tolist())


def pegged():
    v, f, a = block()

    def patch(x0):
        m = (v[:, 2] > 1 - 1e-5) & (v[:, 0] >= x0 - 1e-5) & (v[:, 0] <= x0 + 0.25 + 1e-5) & \
            (v[:, 1] >= 0.25 - 1e-5) & (v[:, 1] <= 0.75 + 1e-5)
        return np.flatnonzero(m).tolist()
    a.interchange = {"top": [patch(0.5), patch(1.0)]}
    return v, f, a


L_CURVE = np.array([[0, 0, 0], [6, 0, 0], [6, 6, 0]], np.float64)
COARSE = core.GenerateParams(sample_spacing=0.07, node_spacing=0.25)


def closed_and_oriented(faces):
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, undirected = np.unique(np.sort(e, axis=1), axis=0, return_counts=True)
    _, directed = np.unique(e, axis=0, return_counts=True)
    return bool((undirected == 2).all() and (directed == 1).all())


def volume(v, f):
    a, b, c = (v[f[:, i]].astype(np.float64) for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def test_generate_along_a_bent_curve_gives_a_closed_solid_of_the_expected_volume():
    v, f, a = block()
    r = core.generate(v, f, L_CURVE, a, params=COARSE)
    assert r.vertices.dtype == np.float32 and r.faces.dtype == np.int32
    assert r.vertices.shape[1] == 3 and r.faces.shape[1] == 3
    assert closed_and_oriented(r.faces)
    # Curve length 12; head 0.5, repeat 1, tail 0.5: n = floor((12 - 1) / 1 + 1/2) = 11, stretch 1.
    assert r.counts["repetitions"] == 11
    assert r.stretch == pytest.approx(1.0)
    # The L of width 1 and height 1 with its outer corner chamfered: 6.5 + 5.5 - 0.125.
    assert volume(r.vertices, r.faces) == pytest.approx(11.875, rel=0.05)
    assert r.counts["removed_samples"] > 0 and r.counts["filler_samples"] > 0
    assert set(r.seconds) == {"sampling", "fitting", "articulation", "solid", "total"}
    assert r.samples.shape == r.normals.shape
    q = core.mesh_quality(r.vertices, r.faces)
    assert q["watertight"] and q["components"] == 1 and q["self_intersections"] == 0


def test_same_seed_is_bit_identical_and_seeds_change_the_picks():
    v, f, a = pegged()
    curve = np.array([[0, 0, 0], [7, 0, 0], [7, 5, 0]], np.float64)
    r1 = core.generate(v, f, curve, a, params=COARSE)
    r2 = core.generate(v, f, curve, a, params=COARSE)
    assert np.array_equal(r1.vertices, r2.vertices) and np.array_equal(r1.faces, r2.faces)
    other = core.GenerateParams(**{**COARSE.__dict__, "seed": 2})
    r3 = core.generate(v, f, curve, a, params=other)
    assert r1.picks.shape == (2 * r1.counts["repetitions"], 4)
    assert not np.array_equal(r1.picks[:, 3], r3.picks[:, 3])


def test_curve_makers():
    h = core.hilbert_curve(2, 3.0)
    assert h.dtype == np.float64 and h.shape[1] == 3
    assert core.check_curve(h) == pytest.approx(45.0)
    t = core.turtle_walk(12, 2.0, seed=3)
    assert core.check_curve(t) == pytest.approx(24.0)
    assert np.array_equal(t, core.turtle_walk(12, 2.0, seed=3))
    w = core.random_walk(5, 5, seed=4)
    assert w.shape == (5, 3)
    v, _, _ = block()
    assert core.default_curve_step(v) == pytest.approx(3.0)


def test_generated_curves_give_closed_solids():
    v, f, a = block()
    for pts in (core.hilbert_curve(2, 3.0), core.turtle_walk(12, 3.0, seed=7)):
        r = core.generate(v, f, pts, a, params=core.GenerateParams(sample_spacing=0.09, node_spacing=0.3))
        assert closed_and_oriented(r.faces)


def test_bad_input_raises_clear_errors():
    v, f, a = block()
    with pytest.raises(core.InfermodError, match="shorter than one template"):
        core.generate(v, f, np.array([[0, 0, 0], [1, 0, 0]], float), a, params=COARSE)
    with pytest.raises(core.InfermodError, match="names vertex"):
        core.generate(v, f, L_CURVE, core.Annotations(repeat=[len(v) + 5]), params=COARSE)
    with pytest.raises(core.InfermodError, match="no anchor samples"):
        core.generate(v, f, L_CURVE, core.Annotations(repeat=list(range(len(v)))), params=COARSE)
    with pytest.raises(core.InfermodError, match="self-overlapping"):
        core.check_curve(np.array([[0, 0, 0], [2, 0, 0], [1, 1, 0], [1, -1, 0]], float))
    with pytest.raises(core.InfermodError, match="zero length"):
        core.generate(v, f, np.array([[0, 0, 0], [0, 0, 0], [5, 0, 0]], float), a, params=COARSE)
    with pytest.raises(ValueError, match="curve points"):
        core.generate(v, f, np.zeros((4, 2)), a)
    with pytest.raises(ValueError, match="tilt"):
        core.generate(v, f, L_CURVE, a, tilt=[0.0])
    with pytest.raises(ValueError, match="at least 2"):
        core.generate(v, f, L_CURVE, core.Annotations(interchange={"s": [[1, 2, 3]]}))


def test_progress_is_reported_and_cancellation_stops():
    v, f, a = block()
    seen = []
    core.generate(v, f, L_CURVE, a, params=COARSE, progress=lambda fr, msg: seen.append((fr, msg)))
    assert seen and seen[-1][0] == pytest.approx(1.0)
    with pytest.raises(core.Cancelled):
        core.generate(v, f, L_CURVE, a, params=COARSE, progress=lambda fr, msg: False)


def test_annotation_sidecar_round_trip():
    a = core.annotations_from_json({"axis": "x", "repeat": [1, 2], "interchange": {"s": [[1], [2]]}})
    assert a.axis == "x" and list(a.repeat) == [1, 2]
    assert core.annotations_to_json(a) == {"axis": "x", "repeat": [1, 2], "interchange": {"s": [[1], [2]]}}
    with pytest.raises(ValueError, match="unknown"):
        core.annotations_from_json({"repaet": []})


def test_faces_solid_is_the_exact_mitered_l_and_refuses_what_it_cannot_carry():
    """solid="faces" along the L (0,0,0) -> (6,0,0) -> (6,6,0): volume = section x length (12),
    every vertex on the L [0, 6.5] x [-0.5, 0.5] u [5.5, 6.5] x [-0.5, 6] (z in [-0.5, 0.5]), and
    far fewer faces than the samples solid; interchange parts and a bad mode name are refused."""
    v, f, a = block()
    faces = core.GenerateParams(sample_spacing=0.07, node_spacing=0.25, solid="faces")
    r = core.generate(v, f, L_CURVE, a, params=faces)
    assert closed_and_oriented(r.faces)
    assert volume(r.vertices, r.faces) == pytest.approx(12.0, abs=1e-4)
    p = r.vertices.astype(float)

    def box_sdf(lo, hi):
        q = np.maximum(np.array(lo) - p, p - np.array(hi))
        return np.where((q > 0).any(axis=1), np.linalg.norm(np.maximum(q, 0), axis=1), q.max(axis=1))

    sdf = np.minimum(box_sdf([0, -0.5, -0.5], [6.5, 0.5, 0.5]), box_sdf([5.5, -0.5, -0.5], [6.5, 6.0, 0.5]))
    assert np.abs(sdf).max() < 1e-5
    rounded = core.generate(v, f, L_CURVE, a, params=COARSE)
    assert len(r.faces) < len(rounded.faces) / 2
    pv, pf, pa = pegged()
    with pytest.raises(core.InfermodError, match="faces solid does not carry interchange parts"):
        core.generate(pv, pf, L_CURVE, pa, params=faces)
    with pytest.raises(core.InfermodError, match="solid must be 'samples' or 'faces'"):
        core.generate(v, f, L_CURVE, a, params=core.GenerateParams(solid="crisp"))
