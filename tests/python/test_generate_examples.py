"""Every example template of blend_examples/generate_templates.py along a Hilbert curve of order
2, a 12-step turtle walk and a hand-made polyline with 90-degree bends given the way an
evaluated Bezier curve is (many points on each straight run): one closed manifold mesh without
self-intersections (issue 7 target; the self-intersection part with INFERMOD_SLOW_TESTS=1)."""
import os
import sys

import numpy as np
import pytest

from infermod import core

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "blend_examples"))
sys.path.insert(0, os.path.join(REPO, "bench"))
import generate_templates  # noqa: E402
from mesh_checks import exact_self_intersections  # noqa: E402


def bezier_like(step):
    """Straight runs joined at 90 degrees, each run given as 12 pieces (a Bezier with vector
    handles evaluated at resolution 12)."""
    corners = np.array([[0, 0, 0], [2, 0, 0], [2, 1.5, 0], [3.5, 1.5, 0], [3.5, 1.5, 1.5]], float) * step
    pts = [corners[0]]
    for a, b in zip(corners[:-1], corners[1:]):
        pts += [a + (b - a) * k / 12 for k in range(1, 13)]
    return np.array(pts)


CURVES = ("hilbert 2", "turtle 12", "bezier-like bends")
@pytest.mark.parametrize("name,label", [(n, c) for n in sorted(generate_templates.TEMPLATES) for c in CURVES])
def test_template_gives_a_closed_solid_along_the_curve(name, label):
    v, f, ann = generate_templates.TEMPLATES[name]()
    a = core.annotations_from_json(ann)
    step = core.default_curve_step(v)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    # Coarse for speed, but at most a quarter of the thinnest wall (the pipe's and the pallet
    # board's are 0.2 thick): the solid needs a few samples across a wall.
    params = core.GenerateParams(sample_spacing=min(diag / 30, 0.05), node_spacing=diag / 8)
    pts = {"hilbert 2": lambda: core.hilbert_curve(2, step), "turtle 12": lambda: core.turtle_walk(12, step, seed=3),
           "bezier-like bends": lambda: bezier_like(step)}[label]()
    r = core.generate(v, f, pts, a, params=params)
    q = core.mesh_quality(r.vertices, r.faces)
    assert q["watertight"], q
    assert q["components"] == 1, q
    # The Embree count over-counts on near-coplanar regions; the exact check decides, but takes
    # 5-15 s per mesh in numpy: run with INFERMOD_SLOW_TESTS=1 to include it.
    if q["self_intersections"] and os.environ.get("INFERMOD_SLOW_TESTS"):
        assert exact_self_intersections(r.vertices, r.faces) == 0


@pytest.mark.parametrize("name,label", [(n, c) for n in ("block", "pipe") for c in CURVES])
def test_faces_solid_of_a_prismatic_template_is_closed_along_the_curve(name, label):
    """The faces solid (the template's own triangles carried along the curve) of the two
    prismatic examples: one closed manifold mesh with the template's section kept (the block
    and the pipe lie along x)."""
    v, f, ann = generate_templates.TEMPLATES[name]()
    a = core.annotations_from_json(ann)
    step = core.default_curve_step(v)
    pts = {"hilbert 2": lambda: core.hilbert_curve(2, step), "turtle 12": lambda: core.turtle_walk(12, step, seed=3),
           "bezier-like bends": lambda: bezier_like(step)}[label]()
    r = core.generate(v, f, pts, a, params=core.GenerateParams(solid="faces", sample_spacing=0.1))
    q = core.mesh_quality(r.vertices, r.faces, self_intersections=False)
    assert q["watertight"] and q["components"] == 1, q
    # The section is kept: a mitered sweep of a section centered on the curve has the volume
    # section area x curve length (the inner and outer wedges at each joint cancel); the
    # section area of a prismatic template is its volume over its length.
    def volume(vv, ff):
        a_, b_, c_ = (vv[ff[:, i]].astype(np.float64) for i in range(3))
        return float(np.einsum("ij,ij->i", a_, np.cross(b_, c_)).sum() / 6.0)

    section = volume(v, f) / float(v[:, 0].max() - v[:, 0].min())
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    assert volume(r.vertices, r.faces) == pytest.approx(section * length, rel=1e-5)


def test_faces_solid_refuses_a_template_whose_section_changes_at_a_joint():
    """The pallet board's feet make its section change along the axis: the joint's two cut
    loops differ, and the faces solid refuses instead of returning an open mesh."""
    v, f, ann = generate_templates.pallet_board()
    step = core.default_curve_step(v)
    with pytest.raises(core.InfermodError, match="faces solid is not closed"):
        core.generate(v, f, bezier_like(step), core.annotations_from_json(ann),
                      params=core.GenerateParams(solid="faces", sample_spacing=0.1))
