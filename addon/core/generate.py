"""Generate (dissertation Ch. IV): a new closed mesh from an annotated template along a curve.

Pure Python over the native module: numpy arrays in, numpy arrays out, no bpy. Errors the
core reports (bad annotations, a curve too short or too tight, ...) raise InfermodError with
the reason; argument shapes are checked here first and raise ValueError naming the argument.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import ProgressCallback, _faces, _points, native

__all__ = ["Annotations", "GenerateParams", "Generated", "generate", "hilbert_curve", "turtle_walk",
           "random_walk", "default_curve_step", "check_curve", "annotations_from_json", "annotations_to_json",
           "mesh_quality"]

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass
class Annotations:
    """Template annotations (docs/formats.md, "Generate annotations").

    axis: "x", "y", "z" or None (the longest bounding-box axis).
    repeat: vertex ids of the repeatable region (its axial extent repeats as a slab).
    interchange: set name -> list of parts, each a list of vertex ids (at least two parts)."""

    axis: Optional[str] = None
    repeat: Sequence[int] = field(default_factory=list)
    interchange: Dict[str, List[Sequence[int]]] = field(default_factory=dict)

    def _native_args(self) -> dict:
        if self.axis is not None and self.axis not in _AXES:
            raise ValueError('axis must be "x", "y", "z" or None, got %r' % (self.axis,))
        sets = []
        for name, parts in sorted(self.interchange.items()):
            if len(parts) < 2:
                raise ValueError("interchange set %r has %d part(s); interchanging needs at least 2" % (name, len(parts)))
            sets.append((str(name), [[int(i) for i in p] for p in parts]))
        return {"axis": -1 if self.axis is None else _AXES[self.axis], "repeat": [int(i) for i in self.repeat],
                "interchange": sets}


def annotations_from_json(data: dict) -> Annotations:
    """Annotations from the parsed sidecar dict {"axis", "repeat", "interchange"}."""
    unknown = set(data) - {"axis", "repeat", "interchange"}
    if unknown:
        raise ValueError("unknown annotation key(s): %s" % ", ".join(sorted(unknown)))
    return Annotations(axis=data.get("axis"), repeat=list(data.get("repeat") or []),
                       interchange={k: [list(p) for p in v] for k, v in (data.get("interchange") or {}).items()})


def annotations_to_json(a: Annotations) -> dict:
    """The sidecar dict for annotations (json.dump it)."""
    return {"axis": a.axis, "repeat": [int(i) for i in a.repeat],
            "interchange": {k: [[int(i) for i in p] for p in v] for k, v in a.interchange.items()}}


@dataclass
class GenerateParams:
    """Parameters of generate(); lengths of 0 take defaults relative to the template's diagonal."""

    node_spacing: float = 0.0  #: spacing of the patches (graph nodes); 0 = diagonal / 10
    sample_spacing: float = 0.0  #: spacing of the surface samples; 0 = diagonal / 50
    relax_iterations: int = 5  #: App. A relaxation passes of the surface samples
    support_required: int = 2  #: fitted neighbors a patch needs before its validation fires
    strip_width: float = 0.0  #: articulation strip width; 0 = 1.5 x sample spacing
    voxel_size: float = 0.0  #: voxel of the solid; 0 = 1.5 x sample spacing x stretch
    seed: int = 1  #: sampling and interchange picks
    build_mesh: bool = True  #: False: only the placed samples
    solid: str = "samples"  #: "samples" (MLS + OpenVDB, rounded edges) or "faces" (the template's own triangles, crisp edges)


@dataclass
class Generated:
    """The result of generate(): the closed mesh, the samples it was built from, and statistics."""

    vertices: np.ndarray  #: (V, 3) float32
    faces: np.ndarray  #: (F, 3) int32, counter-clockwise seen from outside
    samples: np.ndarray  #: (S, 3) float32 placed samples after articulation
    normals: np.ndarray  #: (S, 3) float32
    counts: dict  #: nodes, edges, repetitions, fitted_patches, petri_steps, removed/filler samples, ...
    seconds: dict  #: sampling, fitting, articulation, solid, total
    picks: np.ndarray  #: (K, 4) int32 rows (set, slot, repetition, part) of the interchange picks
    stretch: float  #: axial stretch of the layout
    sample_spacing: float
    node_spacing: float
    cross_section_radius: float
    axis: int


def _curve(points) -> np.ndarray:
    arr = np.ascontiguousarray(points, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("curve points must have shape (N, 3), got %s" % (arr.shape,))
    if not np.isfinite(arr).all():
        raise ValueError("curve point %d is NaN or infinite" % int(np.argwhere(~np.isfinite(arr))[0][0]))
    return arr


def _tilt(tilt, n: int) -> List[float]:
    if tilt is None:
        return []
    t = [float(x) for x in np.asarray(tilt, dtype=np.float64).ravel()]
    if len(t) != n:
        raise ValueError("tilt has %d values for %d curve points" % (len(t), n))
    return t


def generate(vertices, faces, curve_points, annotations: Optional[Annotations] = None, tilt=None,
             params: Optional[GenerateParams] = None, progress: Optional[ProgressCallback] = None) -> Generated:
    """Builds a new closed mesh from the template (vertices (V, 3), faces (F, 3)) along the
    polyline curve_points (N, 3) with optional per-point tilt (radians): patches fitted by the
    colored Petri net (Algorithm 5), mapped on the curve (Algorithm 6), joints cleaned
    (Algorithm 7), the repeat region repeated (Algorithm 8, rounding rule in docs/generate.md)
    and interchangeable parts picked at random per repetition (Algorithm 9).

    params.solid picks the solid: "samples" meshes the placed samples (MLS + OpenVDB, the
    dissertation's), "faces" carries the template's own triangles along the curve (sharp edges
    and flat faces kept; docs/generate.md).

    Raises InfermodError for a curve shorter than the template, a degenerate, self-overlapping or
    too tight curve, annotations naming missing vertices, a template without anchor samples, and
    for the faces solid a template with interchange parts, a twisted curve or a result that
    would not be closed."""
    v = _points(vertices, "vertices")
    f = _faces(faces, "faces", len(v))
    c = _curve(curve_points)
    a = (annotations or Annotations())._native_args()
    p = params or GenerateParams()
    r = native().generate_object(v, f, a["axis"], a["repeat"], a["interchange"], c, _tilt(tilt, len(c)),
                                 float(p.node_spacing), float(p.sample_spacing), int(p.relax_iterations),
                                 int(p.support_required), float(p.strip_width), float(p.voxel_size), int(p.seed),
                                 bool(p.build_mesh), str(p.solid), progress)
    return Generated(**r)


def hilbert_curve(order: int, step: float, three_d: bool = False) -> np.ndarray:
    """Hilbert curve of the given order through 2^order cells per side, cell centers step apart
    (xy plane, or 3D). (N, 3) float64 with straight runs merged."""
    return native().hilbert_curve(int(order), float(step), bool(three_d))


def turtle_walk(steps: int, step: float, three_d: bool = False, seed: int = 1) -> np.ndarray:
    """Self-avoiding turtle walk of `steps` grid steps of length step (seeded). (N, 3) float64."""
    return native().turtle_walk(int(steps), float(step), bool(three_d), int(seed))


def random_walk(min_vertices: int = 4, max_vertices: int = 8, box=(10.0, 10.0, 0.0), min_segment: float = 2.0,
                clearance: float = 1.0, max_turn_degrees: float = 120.0, attempts: int = 200,
                seed: int = 1) -> np.ndarray:
    """Random walk: vertices drawn in [0, box], redrawn when a segment is shorter than
    min_segment, a turn sharper than max_turn_degrees or the walk passes within clearance of
    itself (seeded). (N, 3) float64."""
    return native().random_walk(int(min_vertices), int(max_vertices), tuple(float(x) for x in box),
                                float(min_segment), float(clearance), float(max_turn_degrees), int(attempts), int(seed))


def default_curve_step(vertices, axis: Optional[str] = None) -> float:
    """Grid step the curve makers use for a template: 3 x its largest cross-section extent."""
    return float(native().default_curve_step(_points(vertices, "vertices"), -1 if axis is None else _AXES[axis]))


def check_curve(points, tilt=None) -> float:
    """Validates a polyline (InfermodError for degenerate or self-overlapping ones); returns its length."""
    c = _curve(points)
    return float(native().check_curve(c, _tilt(tilt, len(c))))


def mesh_quality(vertices, faces, self_intersections: bool = True) -> dict:
    """Topology of a triangle mesh (vertices welded at identical positions): counts of boundary,
    non-manifold and misoriented edges, non-manifold vertices, components, the flags manifold
    and watertight, and the number of edges piercing a face (None when not asked)."""
    v = _points(vertices, "vertices")
    return native().mesh_quality(v, _faces(faces, "faces", len(v)), bool(self_intersections))
