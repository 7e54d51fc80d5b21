"""infermod's native core as plain Python: numpy arrays in, numpy arrays out.

Nothing here imports ``bpy``; the Blender layer (``infermod.blender``) and the tests both use
this module. The compiled extension ``_infermod`` sits beside this file (built by CMake, copied
by ``build_addon.py``) and is imported lazily, so the add-on can still register and tell the
user what is wrong when the binary is missing or was built for another Python.
"""
from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np

__all__ = [
    "NativeModuleError", "InfermodError", "Cancelled", "native", "Cloud",
    "read_point_cloud", "write_point_cloud", "read_mesh", "estimate_normals",
    "orient_normals_towards", "orient_normals_by_propagation", "voxel_downsample",
    "statistical_inliers",
]

#: A progress callback: called with (fraction in [0, 1], stage message); returning False cancels.
ProgressCallback = Callable[[float, str], Optional[bool]]


class NativeModuleError(ImportError):
    """The compiled core could not be loaded (missing, or built for another Python)."""


_native = None


def native():
    """The compiled module, imported on first use. Raises NativeModuleError with the reason."""
    global _native
    if _native is None:
        try:
            _native = importlib.import_module(__name__ + "._infermod")
        except ImportError as exc:
            py = "%d.%d" % sys.version_info[:2]
            raise NativeModuleError(
                "infermod's native module could not be loaded into Python %s: %s. This build of "
                "infermod supports CPython 3.11 on Linux x86-64 (Blender 3.4 from Debian, Blender "
                "4.1-5.0); rebuild it with build_addon.py for other versions." % (py, exc)) from exc
    return _native


def __getattr__(name):
    """InfermodError and Cancelled are the native module's exception classes, looked up lazily
    so that importing this module never loads the binary.

    InfermodError: any failure the core reports (bad file, bad parameter, degenerate input).
    Cancelled: a progress callback asked the core to stop (a subclass of InfermodError)."""
    if name == "InfermodError":
        return native().Error
    if name == "Cancelled":
        return native().Cancelled
    raise AttributeError("module %r has no attribute %r" % (__name__, name))


@dataclass
class Cloud:
    """A point cloud read from a file. Arrays are (N, 3) float32; absent channels are None."""

    positions: np.ndarray
    normals: Optional[np.ndarray] = None
    colors: Optional[np.ndarray] = None  #: linear RGB in [0, 1]
    faces: Optional[np.ndarray] = None  #: (F, 3) int32 when the file held a mesh
    viewpoint: Optional[tuple] = None  #: sensor position recorded in the file (PCD VIEWPOINT)
    format: str = ""  #: e.g. "pcd binary_compressed"
    fields: Sequence[str] = field(default_factory=list)
    width: int = 0  #: organized clouds: columns
    height: int = 0  #: organized clouds: rows
    dropped_invalid: int = 0  #: NaN points a PCD reader dropped (missing pixels of an organized cloud, or of any)

    def __len__(self) -> int:
        return int(self.positions.shape[0])


def _points(a, name: str, rows: Optional[int] = None) -> np.ndarray:
    """a as a C-contiguous (N, 3) float32 array; raises ValueError naming the argument."""
    arr = np.ascontiguousarray(a, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("%s must have shape (N, 3), got %s" % (name, arr.shape))
    if rows is not None and arr.shape[0] != rows:
        raise ValueError("%s has %d rows but positions has %d" % (name, arr.shape[0], rows))
    if not np.isfinite(arr).all():
        bad = int(np.argwhere(~np.isfinite(arr))[0][0])
        raise ValueError("%s row %d is NaN or infinite" % (name, bad))
    return arr


def read_point_cloud(path: str) -> Cloud:
    """Reads a point cloud from .ply, .pcd, .xyz/.pts/.txt/.csv/.asc (chosen by extension).

    Raises InfermodError naming the file, the line or byte offset and what was expected."""
    return Cloud(**native().read_point_cloud(str(path)))


def write_point_cloud(path: str, positions, normals=None, colors=None, ascii: bool = False) -> None:
    """Writes .ply/.pcd (binary unless ascii) or .xyz-style text, chosen by extension."""
    p = _points(positions, "positions")
    n = None if normals is None else _points(normals, "normals", len(p))
    c = None if colors is None else _points(colors, "colors", len(p))
    native().write_point_cloud(str(path), p, n, c, ascii)


def read_mesh(path: str):
    """Reads a triangle mesh (.obj or .ply): (vertices (V,3) float32, faces (F,3) int32,
    vertex normals (V,3) float32 or None)."""
    return native().read_mesh(str(path))


def estimate_normals(positions, k: int = 16, viewpoint=None, orient: str = "auto",
                     progress: Optional[ProgressCallback] = None) -> np.ndarray:
    """Unit normals from k-nearest-neighbor PCA, then oriented.

    orient: "viewpoint" (towards ``viewpoint``, the sensor position), "propagation"
    (minimum-spanning-tree propagation, outward for closed scans), "none" (sign arbitrary) or
    "auto" (viewpoint when one is given, else propagation)."""
    p = _points(positions, "positions")
    if orient == "auto":
        orient = "viewpoint" if viewpoint is not None else "propagation"
    if orient not in ("viewpoint", "propagation", "none"):
        raise ValueError("orient must be 'auto', 'viewpoint', 'propagation' or 'none', got %r" % orient)
    if orient == "viewpoint" and viewpoint is None:
        raise ValueError("orient='viewpoint' needs a viewpoint (the sensor position)")
    m = native()
    n = m.estimate_normals(p, int(k), progress)
    if orient == "viewpoint":
        return m.orient_normals_towards(p, n, tuple(float(v) for v in viewpoint))
    if orient == "propagation":
        return m.orient_normals_by_propagation(p, n, int(k), progress)
    return n


def orient_normals_towards(positions, normals, viewpoint) -> np.ndarray:
    """Flips each normal to face viewpoint."""
    p = _points(positions, "positions")
    return native().orient_normals_towards(p, _points(normals, "normals", len(p)), tuple(map(float, viewpoint)))


def orient_normals_by_propagation(positions, normals, k: int = 16,
                                  progress: Optional[ProgressCallback] = None) -> np.ndarray:
    """Consistent orientation by minimum-spanning-tree propagation (Hoppe et al. 1992)."""
    p = _points(positions, "positions")
    return native().orient_normals_by_propagation(p, _points(normals, "normals", len(p)), int(k), progress)


def voxel_downsample(positions, voxel_size: float, normals=None, colors=None):
    """One point per occupied voxel: (positions, normals or None, colors or None)."""
    p = _points(positions, "positions")
    n = None if normals is None else _points(normals, "normals", len(p))
    c = None if colors is None else _points(colors, "colors", len(p))
    return native().voxel_downsample(p, n, c, float(voxel_size))


def statistical_inliers(positions, k: int = 16, std_ratio: float = 2.0) -> np.ndarray:
    """Indices (int32, ascending) of the points that are not statistical outliers."""
    return native().statistical_inliers(_points(positions, "positions"), int(k), float(std_ratio))


# --- surface: MLS projection and meshing (dissertation App. B, Ch. III B.3.a) ----------------

__all__ += ["mls_project", "SurfaceMesh", "mesh_from_samples"]


def mls_project(points, normals, queries=None, h: float = 0.0, h_factor: float = 2.0, c: float = 0.1,
                support: float = 2.0, max_neighbors: int = 256, max_iterations: int = 10,
                tolerance: float = 1e-3, bracket: float = 2.0,
                progress: Optional[ProgressCallback] = None):
    """Projects points onto the moving-least-squares surface of oriented samples (Amenta and
    Kil; dissertation Eqs. B.7-B.10): (projected points (Q, 3) float32, unit normals (Q, 3)).

    points, normals: the samples, (N, 3), N >= 10, normals oriented (any non-zero length).
    queries: points to project, (Q, 3); None projects the samples themselves (smoothing them).
    h: Gaussian kernel width of Eq. B.8, a length; 0 = h_factor x the sample spacing (k-NN).
    c: weight of the tangential distance in Eq. B.9 (0 = plane distance only, 1 = Euclidean).
    support: samples farther than support x h are ignored; max_neighbors caps their number.
    max_iterations, tolerance: line minimizations per point; stop when a step < tolerance x h.
    bracket: Brent's method searches [-bracket x h, bracket x h] along the MLS normal.
    Raises InfermodError for degenerate input (fewer than 10 samples, samples on one line,
    zero normals) and ValueError for arrays of the wrong shape or with NaN."""
    p = _points(points, "points")
    n = _points(normals, "normals", len(p))
    q = None if queries is None else _points(queries, "queries")
    r = native().mls_project(p, n, q, float(h), float(h_factor), float(c), float(support), int(max_neighbors),
                             int(max_iterations), float(tolerance), float(bracket), progress)
    return r["points"], r["normals"]


@dataclass
class SurfaceMesh:
    """A closed triangle mesh from mesh_from_samples; unpacks as ``vertices, faces = ...``."""

    vertices: np.ndarray  #: (V, 3) float32
    faces: np.ndarray  #: (F, 3) int32, counter-clockwise seen from outside
    h: float = 0.0  #: MLS kernel width used (0 when project=False)
    spacing: float = 0.0  #: sample spacing measured
    voxel_size: float = 0.0
    active_voxels: int = 0  #: voxels in the narrow band
    components: int = 0  #: connected components before clean-up
    components_removed: int = 0
    seconds: dict = field(default_factory=dict)  #: wall time per stage: projection, grid, meshing, cleanup, total

    def __iter__(self):
        return iter((self.vertices, self.faces))


def mesh_from_samples(points, normals, voxel_size: float = 0.0, h: float = 0.0, c: float = 0.1,
                      adaptivity: float = 0.0, band_width: int = 1, voxel_factor: float = 1.5,
                      h_factor: float = 2.0, max_iterations: int = 10, tolerance: float = 1e-3,
                      min_component_volume_fraction: float = 0.01, project: bool = True,
                      progress: Optional[ProgressCallback] = None) -> SurfaceMesh:
    """A closed, manifold, outward-facing triangle mesh from oriented samples covering an
    object's whole boundary: MLS projection (see mls_project; skipped when project is False),
    the signed distance in a narrow band of an OpenVDB grid, OpenVDB volume-to-mesh, and removal
    of components enclosing less than min_component_volume_fraction of the largest (interior
    bubbles, loose fragments).

    voxel_size: 0 = voxel_factor x the sample spacing. band_width: voxels kept on each side of
    every voxel holding a sample. adaptivity in [0, 1]: 0 gives uniform triangles, higher
    values merge flat regions. h, c, h_factor, max_iterations, tolerance: as in mls_project.
    Raises InfermodError for degenerate input or options out of range, Cancelled when progress
    returns False."""
    p = _points(points, "points")
    n = _points(normals, "normals", len(p))
    r = native().mesh_from_samples(p, n, float(voxel_size), float(voxel_factor), int(band_width), float(h),
                                   float(h_factor), float(c), int(max_iterations), float(tolerance),
                                   float(adaptivity), float(min_component_volume_fraction), bool(project), progress)
    return SurfaceMesh(**r)


# --- Template analysis: the prior library of Algorithm 1 (dissertation Ch. III B.1, App. A) ---

__all__ += ["AnalysisParams", "Priors", "analysis_defaults", "analyze", "analyze_cached", "read_prior_library"]


@dataclass
class AnalysisParams:
    """Parameters of the template analysis. A field left at None takes the core's default
    (``analysis_defaults()`` lists them; the dissertation's values where it gives one). Lengths
    are in the template's units."""

    delta: Optional[float] = None  #: support radius; 0/None = delta_fraction x bounding-box diagonal
    delta_fraction: Optional[float] = None  #: default 0.05
    alpha: Optional[float] = None  #: support angle of Eq. 3.1 in degrees, default 95
    omega: Optional[int] = None  #: moment order (Eq. 3.3), default 5 (55 moments)
    samples: Optional[int] = None  #: number of priors; 0 = from spacing
    spacing: Optional[float] = None  #: sample spacing when samples is 0; 0 = delta
    sample_iterations: Optional[int] = None  #: App. A relaxation passes for the samples, default 20
    subsamples: Optional[int] = None  #: sub-samples per patch, default 100
    subsample_iterations: Optional[int] = None  #: relaxation passes for the sub-samples, default 10
    feature_angle: Optional[float] = None  #: dihedral angle of a feature edge (Eq. 3.5), default 45
    occlusion_rays: Optional[int] = None  #: Hammersley rays per sample (Eq. 3.6), default 256
    tau_scale: Optional[float] = None  #: bounding-sphere radius in half-diagonals (>= 1), default 1
    max_ring: Optional[int] = None  #: ring sizes stored in the graph (Eq. 3.9), default 2
    seed: Optional[int] = None  #: every random choice derives from it, default 1

    def to_native(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if v is not None}


@dataclass
class Priors:
    """An analyzed template: one prior (patch) per sample, and the neighbor graph (Fig. 18).

    Per-sample arrays have S rows. Concatenated per-patch lists use offsets: the faces of patch i
    are ``patch_faces[patch_offsets[i]:patch_offsets[i+1]]`` (likewise subsamples, rings)."""

    samples: np.ndarray  #: (S, 3) float32 sample positions mu
    normals: np.ndarray  #: (S, 3) float32 unit normals of the faces the samples lie on
    sample_faces: np.ndarray  #: (S,) int32
    patch_offsets: np.ndarray  #: (S+1,) int64
    patch_faces: np.ndarray  #: int32 faces of each patch (Eq. 3.1)
    subsample_offsets: np.ndarray  #: (S+1,) int64
    subsamples: np.ndarray  #: (sum, 3) float32 sub-samples inside each support sphere
    frames: np.ndarray  #: (S, 4, 4) float64 T_p->n, x_n = s R (x - c), as homogeneous matrices
    signatures: np.ndarray  #: (S, M) float64 moment signatures (Eq. 3.3), M = 55 for omega 5
    feature_lengths: np.ndarray  #: (S,) summed feature-edge length inside each support sphere
    feature_weights: np.ndarray  #: (S,) w_feat in [0, 1] (Eq. 3.5); all 1 without features
    occlusion_weights: np.ndarray  #: (S,) w_occl in [0, 1] (Eq. 3.6)
    edges: np.ndarray  #: (E, 2) int32 node pairs i < j whose support spheres overlap
    edge_offsets: np.ndarray  #: (E, 3) mu_j - mu_i (sigma_prior_offset of Eq. 3.8)
    edge_canonical_offsets: np.ndarray  #: (E, 3) mu_j in node i's canonical frame
    edge_relative: np.ndarray  #: (E, 4, 4) T_j T_i^-1: maps node i's frame onto node j's
    ring_offsets: np.ndarray  #: (S+1,) int64
    ring_nodes: np.ndarray  #: int32 nodes at graph distance 1..max_ring, nearer rings first
    ring_distance: np.ndarray  #: uint8 their distances
    max_ring: int = 2
    delta: float = 0.0  #: support radius used
    diagonal: float = 0.0  #: bounding-box diagonal of the template
    area: float = 0.0  #: surface area of the template
    delta_clamped: bool = False  #: delta was larger than the template and was reduced to the diagonal
    options: dict = field(default_factory=dict)  #: the parameters as given (core names)
    timings: dict = field(default_factory=dict)  #: wall seconds per stage and "total"
    symmetries: dict = field(default_factory=dict)  #: the template's symmetries, as detect_symmetries returns them

    def __len__(self) -> int:
        return int(self.samples.shape[0])

    def patch(self, i: int) -> np.ndarray:
        """Faces of patch i."""
        return self.patch_faces[self.patch_offsets[i]:self.patch_offsets[i + 1]]

    def patch_subsamples(self, i: int) -> np.ndarray:
        """Sub-samples of patch i, (N, 3)."""
        return self.subsamples[self.subsample_offsets[i]:self.subsample_offsets[i + 1]]

    def ring(self, i: int):
        """(nodes, distances) within max_ring edges of node i."""
        b, e = self.ring_offsets[i], self.ring_offsets[i + 1]
        return self.ring_nodes[b:e], self.ring_distance[b:e]


def _faces(a, name: str, vertex_count: int) -> np.ndarray:
    """a as a C-contiguous (F, 3) int32 array of valid vertex indices; raises ValueError."""
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("%s must have shape (F, 3), got %s" % (name, arr.shape))
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError("%s must hold integer vertex indices, got %s" % (name, arr.dtype))
    if arr.size and (arr.min() < 0 or arr.max() >= vertex_count):
        raise ValueError("%s names vertex %d but there are %d vertices" % (
            name, int(arr.max() if arr.max() >= vertex_count else arr.min()), vertex_count))
    return np.ascontiguousarray(arr, dtype=np.int32)


def _params(params, overrides) -> dict:
    if params is None:
        params = AnalysisParams()
    elif isinstance(params, dict):
        params = AnalysisParams(**params)
    elif not isinstance(params, AnalysisParams):
        raise TypeError("params must be an AnalysisParams, a dict or None, got %r" % type(params).__name__)
    if overrides:
        params = AnalysisParams(**{**params.__dict__, **overrides})
    return params.to_native()


def analysis_defaults() -> AnalysisParams:
    """The core's default analysis parameters."""
    return AnalysisParams(**native().analysis_defaults())


def analyze(vertices, faces, params=None, progress: Optional[ProgressCallback] = None, **overrides) -> Priors:
    """Analyses a template mesh into priors (Algorithm 1): evenly spread samples (area-weighted
    placement and repulsion relaxation, App. A); per sample its patch (faces within delta whose
    normals deviate less than alpha, Eq. 3.1), sub-samples inside the support sphere, canonical
    frame, moment signature (Eqs. 3.2-3.3), feature-density weight (Eq. 3.5) and ambient-occlusion
    weight (Eq. 3.6); and the neighbor graph with relative frames and rings.

    vertices (V, 3) float32, faces (F, 3) int; params an AnalysisParams (or dict), overridden by
    keyword arguments (``analyze(v, f, samples=500)``). Seeded and deterministic. Zero-area faces
    are ignored, coincident vertices welded, a delta larger than the template clamped
    (``delta_clamped``). Raises ValueError for malformed arrays, InfermodError for a degenerate
    mesh or bad parameters, Cancelled when progress returns False."""
    v = _points(vertices, "vertices")
    f = _faces(faces, "faces", len(v))
    return Priors(**native().analyze_template(v, f, _params(params, overrides), progress))


def analyze_cached(cache_path: str, name: str, vertices, faces, params=None,
                   progress: Optional[ProgressCallback] = None, **overrides):
    """analyze(), through the prior library file at cache_path: when it holds an entry called
    name for the same mesh and parameters (a hash of both), that entry is returned; otherwise the
    template is analyzed and the file rewritten. A missing, stale (other format version) or
    corrupt file is never trusted: it is rebuilt.

    Returns (priors, reused: bool, problem: str), problem saying why an existing file was not
    usable ("" when it was, or when there was none)."""
    v = _points(vertices, "vertices")
    f = _faces(faces, "faces", len(v))
    d, reused, problem = native().analyze_cached(str(cache_path), str(name), v, f, _params(params, overrides), progress)
    return Priors(**d), bool(reused), str(problem)


def read_prior_library(path: str) -> dict:
    """The templates of a prior library file (written by analyze_cached or ``infermod analyze``)
    as {name: Priors}. Raises InfermodError for a missing, stale or corrupt file."""
    return {name: Priors(**d) for name, d in native().read_prior_library(str(path)).items()}


__all__ += ["sample_surface", "detect_symmetries", "evaluate"]


def detect_symmetries(vertices, faces, mean_tolerance: float = 0.0, tail_tolerance: float = 0.0, seed: int = 1) -> dict:
    """The rotations about its center that map a template mesh onto itself (the core's
    detect_symmetries): candidate axes from the surface's principal axes and dominant face
    normals, turns by 360/k degrees (k = 2..12), continuous axes, half turns perpendicular to
    the main axis, closed under composition. A tolerance of 0 takes the core's default
    (docs/symmetry.md says how it was chosen).

    Returns a dict: ``rotations`` (K, 3, 3) float64 about ``center``, identity first (with a
    continuous axis, the flips only); ``continuous`` and ``axis``; ``spherical`` (every rotation);
    ``extent`` (the length the tolerances refer to); ``tests`` (every rotation tried with its mean
    and 90th-percentile distance as fractions of the extent)."""
    v = _points(vertices, "vertices")
    f = _faces(faces, "faces", len(v))
    return native().detect_symmetries(v, f, float(mean_tolerance), float(tail_tolerance), int(seed))


def evaluate(truth: str, result: str, metric: str = "strict", threshold: float = 0.1, camera=None) -> dict:
    """Scores RESULT.json (path result) against SCENE.json (path truth) as ``infermod eval``
    does for recognition. metric "strict" (default) calls a found object correct when its ADD,
    minimized over the template's symmetries, is below threshold x the true object's diameter
    (plain ADD for a template without symmetry); "add-s" is the closest-point ADD-S of the
    figures before issue 18, which forgives turns about the center.

    Returns a dict: ``correct``, ``precision``, ``recall``, ``f1``, error counts,
    ``average_recall_mssd`` (BOP's AR of MSSD over thresholds 0.05..0.5 of the diameter) and
    ``recall_mssd`` (per threshold), ``truth_objects`` (outcome, ``add_s``, ``add``, ``mssd`` as
    fractions of the diameter, rotation and translation error) and ``symmetries`` per template.
    camera (fx, fy, cx, cy, width), for a cloud that is one depth frame in its camera's frame,
    adds BOP's MSPD: ``mspd`` per object (pixels) and ``average_recall_mspd`` / ``recall_mspd``
    over 5..50 pixels x width / 640 (docs/formats.md).
    Raises ValueError for an unknown metric, InfermodError for unreadable files or a bad camera."""
    if metric not in ("strict", "add-s"):
        raise ValueError("metric must be 'strict' or 'add-s', got %r" % (metric,))
    cam = [] if camera is None else [float(x) for x in camera]
    return native().evaluate(str(truth), str(result), metric, float(threshold), cam)


def sample_surface(vertices, faces, count: int = 0, spacing: float = 0.0, iterations: int = 20, seed: int = 1):
    """Evenly spread points on a mesh (App. A): count points placed with probability
    proportional to area, then iterations passes of repulsion relaxation (0 keeps the random
    placement). count 0 derives the count from spacing (hexagonal packing). Returns
    (positions (N, 3) float32, faces (N,) int32: the face each point lies on)."""
    v = _points(vertices, "vertices")
    f = _faces(faces, "faces", len(v))
    return native().sample_surface(v, f, int(count), float(spacing), int(iterations), int(seed))


# --- generate (Ch. IV): in its own module, re-exported here -----------------------------------
from .generate import (Annotations, GenerateParams, Generated, generate, hilbert_curve,  # noqa: E402
                         turtle_walk, random_walk, default_curve_step, check_curve, annotations_from_json,
                         annotations_to_json, mesh_quality)

__all__ += ["Annotations", "GenerateParams", "Generated", "generate", "hilbert_curve", "turtle_walk",
            "random_walk", "default_curve_step", "check_curve", "annotations_from_json", "annotations_to_json",
            "mesh_quality"]


# --- Reconstruct: recognition in a cluttered cloud (dissertation Ch. III B.2-B.3) -------------

from .reconstruct import (FoundObject, ReconstructOptions, ReconstructResult, Reconstructor,  # noqa: E402
                          default_prior_cache, estimate_oriented_normals, reconstruct)

__all__ += ["ReconstructOptions", "FoundObject", "ReconstructResult", "Reconstructor", "reconstruct",
            "estimate_oriented_normals", "default_prior_cache"]

# --- Tiling: a cloud too large for one job, cut and merged (docs/tiling.md) -------------------

from .tiling import merge_results, safe_tile_overlap, tile_cloud  # noqa: E402

__all__ += ["tile_cloud", "merge_results", "safe_tile_overlap"]


@dataclass
class Scan:
    """A synthetic scan: the returned points in view and pixel order, with per-point labels."""

    positions: np.ndarray  #: (N, 3) float32
    normals: np.ndarray  #: (N, 3) float32, the hit triangles' normals facing the scanner
    instance: np.ndarray  #: (N,) int32: index of the object hit, -1 for the ground
    view: np.ndarray  #: (N,) int32: the view that saw each point
    viewpoints: list  #: scanner positions
    #: per view of a device sensor: dict(width, height, focal_px, viewpoint, rotation (3, 3)
    #: camera to scene with columns image x, image y (down), optical axis, positions (H, W, 3)
    #: with NaN where nothing returned, instance (H, W) with -2 for no return)
    images: list
    rays: int = 0
    hits: int = 0  #: exact ray hits before the sensor model


SENSORS = ("ideal", "kinect", "realsense", "laser")


def scan(objects, sensor: str = "ideal", views: int = 4, viewpoints=None, targets=None, resolution: int = 256,
         noise: float = 0.0, keep: float = 1.0, ground: bool = True, ground_z: float = 0.0, distance: float = 2.5,
         elevation: float = 40.0, seed: int = 1) -> Scan:
    """Scans meshes (a list of (vertices, faces) in scene coordinates) as ``infermod scan`` does.

    sensor: "ideal" (exact hits plus ``noise``, ``resolution`` rays per image axis) or a device,
    "kinect", "realsense" or "laser", which uses its own image, field of view and noise, reads the
    scene in meters and returns organized images (docs/sensor_models.md). distance is in
    bounding-sphere radii of the objects; viewpoints (with optional targets) override the ring."""
    if sensor not in SENSORS:
        raise ValueError("sensor must be one of %s, got %r" % (", ".join(SENSORS), sensor))
    objs = []
    for i, (v, f) in enumerate(objects):
        vv = _points(v, "objects[%d] vertices" % i)
        objs.append((vv, _faces(f, "objects[%d] faces" % i, len(vv))))
    vps = [[float(x) for x in p] for p in (viewpoints or [])]
    tgs = [[float(x) for x in p] for p in (targets or [])]
    d = native().simulate_scan(objs, sensor, int(views), vps, tgs, int(resolution), float(noise), float(keep), bool(ground),
                               float(ground_z), float(distance), float(elevation), int(seed))
    for im in d["images"]:
        im["positions"] = im["positions"].reshape(im["height"], im["width"], 3)
        im["instance"] = im["instance"].reshape(im["height"], im["width"])
    return Scan(**d)
