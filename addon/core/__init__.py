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
    dropped_invalid: int = 0  #: NaN points dropped (missing pixels of an organized cloud)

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
    """Unit normals from k-nearest-neighbour PCA, then oriented.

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
                support: float = 2.0, max_neighbours: int = 256, max_iterations: int = 10,
                tolerance: float = 1e-3, bracket: float = 2.0,
                progress: Optional[ProgressCallback] = None):
    """Projects points onto the moving-least-squares surface of oriented samples (Amenta and
    Kil; dissertation Eqs. B.7-B.10): (projected points (Q, 3) float32, unit normals (Q, 3)).

    points, normals: the samples, (N, 3), N >= 10, normals oriented (any non-zero length).
    queries: points to project, (Q, 3); None projects the samples themselves (smoothing them).
    h: Gaussian kernel width of Eq. B.8, a length; 0 = h_factor x the sample spacing (k-NN).
    c: weight of the tangential distance in Eq. B.9 (0 = plane distance only, 1 = Euclidean).
    support: samples farther than support x h are ignored; max_neighbours caps their number.
    max_iterations, tolerance: line minimisations per point; stop when a step < tolerance x h.
    bracket: Brent's method searches [-bracket x h, bracket x h] along the MLS normal.
    Raises InfermodError for degenerate input (fewer than 10 samples, samples on one line,
    zero normals) and ValueError for arrays of the wrong shape or with NaN."""
    p = _points(points, "points")
    n = _points(normals, "normals", len(p))
    q = None if queries is None else _points(queries, "queries")
    r = native().mls_project(p, n, q, float(h), float(h_factor), float(c), float(support), int(max_neighbours),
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
