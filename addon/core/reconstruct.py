"""The Reconstruct pipeline (dissertation Ch. III B.2-B.3, Algorithms 2-4) on numpy arrays:
recognize analyzed templates in a scene cloud, one object at a time, and build one closed
solid per object found. Re-exported by ``infermod.core``; no ``bpy`` here."""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Optional, Sequence, Tuple

import numpy as np

from . import Cloud, ProgressCallback, _faces, _points, native

__all__ = ["ReconstructOptions", "FoundObject", "ReconstructResult", "Reconstructor", "reconstruct",
           "estimate_oriented_normals"]


@dataclass
class ReconstructOptions:
    """The main settings of the pipeline; the defaults are the core's (``ReconstructOptions``
    and ``TemplateModelOptions`` in native/include/infermod/recognize/). Lengths are in the
    cloud's units; 0 for a length or tolerance means "derived" as described."""

    delta: float = 0.0  #: support radius of the template patches; 0 = delta_fraction x each template's diagonal
    delta_fraction: float = 0.05  #: delta as a fraction of the template's bounding-box diagonal
    alpha: float = 95.0  #: support angle of Eq. 3.1 in degrees, for template and cloud patches
    omega: int = 5  #: moment order of the signatures (Eq. 3.3)
    ring: int = 2  #: ring size r_max of Eq. 3.9 (0..2; 0 = the root alone decides)
    kappa: float = 0.01  #: similarity scale: s(p, c) = exp(-d / kappa) (Eqs. 3.4, 3.7, 3.9); > 0
    normal_weight: float = 2.0  #: weight of the normal moments in the descriptor distance; 0 = the dissertation's signature
    sign_flips: bool = True  #: compare signatures under the 4 proper axis flips (False = the single canonical frame)
    tol_root: float = 0.0  #: starting root tolerance for every template; 0 = calibrated per template
    tol_ring: float = 0.0  #: starting ring tolerance; 0 = calibrated per template
    scales: Sequence[float] = (1.0,)  #: instance scales searched (concentric spheres, Example 13)
    estimate_scale: bool = False  #: refine each object's scale (else the matched sphere's)
    removal: str = "surface"  #: points an object explains: "surface" (near its posed surface) or "box" (its oriented box, the fast mode)
    ground: str = "auto"  #: remove the dominant plane first: "auto" (when it holds >= 30% of the points), "on", "off"
    max_objects: int = 0  #: stop after this many objects; 0 = no limit
    sweep: bool = True  #: after the patch search, search leftover clusters by point-pair voting (finds sparsely scanned objects)
    rank_noisy_by_coverage: bool = True  #: in a noisy cloud, rival templates for one place are ranked by quality times coverage (False = quality alone)
    sweep_pool: bool = True  #: the sweep's last pass votes over all leftover points at once (objects an occluder split into pieces)
    max_patch_points: float = 6.0  #: thin a denser cloud to about this many points per support sphere of the smallest template (0 = every point)
    noise: float = -1.0  #: sigma of the cloud's position noise; < 0 = measured on the cloud, 0 = none (widens the distance tests, smooths normals and points)
    viewpoint: Optional[Tuple[float, float, float]] = None  #: the scanner position of a cloud from one view, if known
    use_viewpoint: bool = True  #: a cloud with a viewpoint (one view): judge candidates by what the scanner could have seen of them
    empty_gap_cells: int = 1  #: with a viewpoint: a direction with no return this many map cells around counts as looked through (-1 = unknown)
    max_below_ground: float = 0.1  #: a candidate with more of its template deeper under the removed ground plane than this share fails (1 = no test)
    sparse_normal_points: float = 3.0  #: a cloud with fewer points per disc of the smallest delta gets adaptive-neighborhood normals; 0 = never
    seed: int = 1  #: seeds the analysis, seed rounds and RANSAC: the same inputs give the same result on any thread count
    build_solids: bool = True  #: reconstruct(): build each object's closed mesh (MLS + contouring)

    def to_native(self) -> dict:
        if self.removal not in ("surface", "box"):
            raise ValueError("options.removal must be 'surface' or 'box', got %r" % (self.removal,))
        if self.ground not in ("auto", "on", "off"):
            raise ValueError("options.ground must be 'auto', 'on' or 'off', got %r" % (self.ground,))
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["scales"] = [float(s) for s in self.scales]
        d["viewpoint"] = None if self.viewpoint is None else [float(x) for x in self.viewpoint]
        return d


@dataclass
class FoundObject:
    """One recognized object."""

    template: str  #: the template's name
    pose: np.ndarray  #: (4, 4) float64 template -> cloud similarity, x_cloud = s R x + t
    score: float  #: mean similarity of the fitted patches times (1 - contradicted share), in [0, 1]
    root_score: float = 0.0  #: Eq. 3.7 of the root that started the match
    ring_score: float = 0.0  #: Eq. 3.9
    patches_fitted: int = 0  #: priors matched to cloud data and fitted by ICP
    patches_inferred: int = 0  #: occluded priors placed by the propagated transform
    patches_contradicted: int = 0
    found_by: str = "patches"  #: "patches" (the dissertation's seed search) or "point pairs" (the leftover sweep)
    coverage: float = 0.0  #: fraction of the template surface explained by cloud points
    removed_points: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))  #: cloud indices it explains
    scale: float = 1.0  #: the pose's uniform scale
    vertices: Optional[np.ndarray] = None  #: (V, 3) float32 closed solid in cloud coordinates, when built
    faces: Optional[np.ndarray] = None  #: (F, 3) int32
    handle: int = -1  #: Reconstructor step mode: what accept/reject/solid take
    solid_error: str = ""  #: reconstruct(): why the solid could not be built ("" when it was, or not asked for)

    @classmethod
    def _from_native(cls, d: dict) -> "FoundObject":
        solid = d.pop("solid", None)
        obj = cls(**d)
        if solid is not None:
            obj.vertices, obj.faces = solid
        return obj


@dataclass
class ReconstructResult:
    """What a run found and what it left."""

    objects: list  #: FoundObject per object kept, in the order found
    leftover: np.ndarray  #: int32 indices of active points no object explained (not the ground)
    ground: np.ndarray  #: int32 indices of the removed dominant plane
    templates: list  #: per template: name, tol_root/tol_ring in force, calibration counts, priors, delta, ...
    stats: dict  #: seeds, hypotheses, structure/verification failures, duplicates, rejected, stop_reason, ...
    timings: dict  #: wall seconds: analysis, calibration, setup, search, structure, sweep, solids, total
    cloud_density: float = 0.0  #: points per unit area measured on the cloud
    normals_estimated: bool = False  #: the cloud had no normals; they were estimated (see estimate_oriented_normals)
    cache_problem: str = ""  #: why an existing prior cache file was not used ("" when fine or absent)


def estimate_oriented_normals(positions, k: int = 16, progress: Optional[ProgressCallback] = None):
    """Unit normals for a cloud without them, by the core's one policy (the CLI's too): k-NN
    PCA, oriented by propagation. Returns (normals (N, 3) float32, how: "viewpoint" or
    "propagation")."""
    return native().estimate_oriented_normals(_points(positions, "positions"), int(k), progress)


def _cloud_arrays(cloud, normals, progress):
    if isinstance(cloud, Cloud):
        positions, normals = cloud.positions, cloud.normals if normals is None else normals
    else:
        positions = cloud
    p = _points(positions, "cloud positions")
    if len(p) == 0:
        raise native().Error("reconstruct: the point cloud is empty")
    if normals is None:
        n, _how = estimate_oriented_normals(p, 16, progress)
        return p, n, True
    return p, _points(normals, "cloud normals", len(p)), False


def _templates(templates) -> list:
    """[(name, vertices, faces)] from a dict {name: (vertices, faces)} or a sequence of triples."""
    items = list(templates.items()) if isinstance(templates, dict) else list(templates)
    if not items:
        raise native().Error("reconstruct: the template list is empty")
    out = []
    for i, item in enumerate(items):
        if isinstance(templates, dict):
            name, (v, f) = item[0], item[1]
        else:
            if len(item) != 3:
                raise ValueError("templates[%d] must be (name, vertices, faces)" % i)
            name, v, f = item
        v = _points(v, "template %r vertices" % (name,))
        out.append((str(name), v, _faces(f, "template %r faces" % (name,), len(v))))
    return out


def _options(options, cloud=None) -> dict:
    if options is None:
        options = ReconstructOptions()
    elif isinstance(options, dict):
        options = ReconstructOptions(**options)
    elif not isinstance(options, ReconstructOptions):
        raise TypeError("options must be a ReconstructOptions, a dict or None, got %r" % type(options).__name__)
    d = options.to_native()
    # A file's recorded sensor position (PCD VIEWPOINT) serves unless the options give one.
    if d["viewpoint"] is None and isinstance(cloud, Cloud) and cloud.viewpoint is not None:
        d["viewpoint"] = [float(x) for x in cloud.viewpoint]
    return d


def _result(d: dict, objects, normals_estimated: bool) -> ReconstructResult:
    return ReconstructResult(objects=objects, leftover=d["leftover"], ground=d["ground"], templates=d["templates"],
                             stats=d["stats"], timings=d["timings"], cloud_density=d["cloud_density"],
                             normals_estimated=normals_estimated, cache_problem=d["cache_problem"])


def reconstruct(cloud, templates, options=None, progress: Optional[ProgressCallback] = None,
                normals=None, prior_cache: str = "") -> ReconstructResult:
    """Recognizes the templates in the cloud and keeps every object found (the automatic mode).

    cloud: a Cloud or (N, 3) positions; normals (N, 3) pointing out of the objects (towards
    the scanner) come from ``normals``, else the Cloud's, else are estimated. templates:
    {name: (vertices (V, 3), faces (F, 3))} or [(name, vertices, faces)], in the cloud's units.
    options: ReconstructOptions (or a dict of its fields). prior_cache: a prior library file;
    templates analyzed before with the same parameters are not analyzed again.

    Order (as ``infermod reconstruct``): each template is oriented outward and analyzed
    (Algorithm 1), the cloud's density measured, each template's starting tolerances
    calibrated on synthetic scans of itself, then the scene loop runs and (build_solids) each
    object's closed mesh is built. Raises ValueError for malformed arrays, InfermodError for an
    empty cloud, NaN values, an empty template list, a template more than 100 times larger
    than the cloud, or bad options; Cancelled when progress returns False or raises."""
    p, n, estimated = _cloud_arrays(cloud, normals, progress)
    d = native().reconstruct(p, n, _templates(templates), _options(options, cloud), str(prior_cache or ""), progress)
    return _result(d, [FoundObject._from_native(o) for o in d["objects"]], estimated)


class Reconstructor:
    """The scene loop one object at a time (the dissertation's semi-automatic mode)::

        r = Reconstructor(cloud, templates)
        while (obj := r.next()) is not None:
            r.accept(obj) if looks_right(obj) else r.reject(obj)
        result = r.result()

    The constructor does the preparation of ``reconstruct`` (analysis, calibration; arguments
    and errors as there) and may take a while. next() finds the next candidate, whose points
    are still in the cloud; accept() removes them, reject() keeps them and the same template is
    not proposed near the same place again. Not thread-safe: call it from one thread at a time
    (any one: the core releases the GIL)."""

    def __init__(self, cloud, templates, options=None, progress: Optional[ProgressCallback] = None,
                 normals=None, prior_cache: str = ""):
        p, n, self.normals_estimated = _cloud_arrays(cloud, normals, progress)
        self._native = native().Reconstructor(p, n, _templates(templates), _options(options, cloud),
                                              str(prior_cache or ""), progress)
        self._kept = []

    def next(self, progress: Optional[ProgressCallback] = None) -> Optional[FoundObject]:
        """The next candidate, or None when the evidence has run out (result().stats["stop_reason"])."""
        d = self._native.next(progress)
        return None if d is None else FoundObject._from_native(d)

    def accept(self, obj: FoundObject) -> None:
        """Keeps obj: its points leave the cloud."""
        self._native.accept(int(obj.handle))
        self._kept.append(obj)

    def reject(self, obj: FoundObject) -> None:
        """Discards obj: its points stay."""
        self._native.reject(int(obj.handle))

    def solid(self, obj: FoundObject, progress: Optional[ProgressCallback] = None) -> Tuple[np.ndarray, np.ndarray]:
        """obj's closed mesh in cloud coordinates (Algorithm 4): (vertices (V, 3) float32,
        faces (F, 3) int32); also stored on obj. Raises InfermodError when the surface cannot be
        built (too few samples)."""
        obj.vertices, obj.faces = self._native.solid(int(obj.handle), progress)
        return obj.vertices, obj.faces

    def result(self) -> ReconstructResult:
        """The objects accepted so far, the leftover points, stats and timings."""
        return _result(self._native.result(), list(self._kept), self.normals_estimated)
