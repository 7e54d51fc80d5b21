"""The point-cloud import pipeline as plain numpy: read, thin, clean, estimate normals.

No bpy here (the glTF-Blender-IO split): the operator gathers its properties into
ImportOptions, calls prepare_cloud(), and only then builds anything in bpy.data, so a failure
anywhere in this file leaves the scene untouched.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .. import core

#: Progress sink for the whole import: (fraction in [0, 1], stage message); returning False
#: (not None) asks the import to stop, as for the core's progress callbacks.
ProgressSink = Callable[[float, str], Optional[bool]]


@dataclass
class ImportOptions:
    """What the import operator asks for; each field mirrors one operator property."""

    estimate_normals: bool = True  #: estimate normals when the file has none
    k: int = 16  #: neighbors for normal estimation, orientation and outlier statistics
    voxel_size: float = 0.0  #: voxel edge length for down-sampling, in file units; 0 = off
    remove_outliers: bool = False  #: drop statistical outliers (mean k-NN distance test)
    outlier_std_ratio: float = 2.0  #: outlier threshold, in standard deviations of that distance


@dataclass
class PreparedCloud:
    """A cloud ready to be put into the scene. Arrays are C-contiguous (N, 3) float32."""

    positions: np.ndarray
    normals: Optional[np.ndarray]
    colors: Optional[np.ndarray]
    normals_source: str  #: "file", "estimated (viewpoint)", "estimated (propagation)" or "none"
    points_read: int  #: points in the file (after the reader dropped NaN points)
    dropped_invalid: int  #: NaN points the reader dropped
    format: str  #: the reader's description, e.g. "pcd binary_compressed"
    seconds: float  #: wall time of the native work
    viewpoint: Optional[tuple] = None  #: the sensor position the file records (PCD VIEWPOINT), if any

    def __len__(self) -> int:
        return int(self.positions.shape[0])


class _Stages:
    """Maps each stage's own 0..1 progress into one overall fraction for the UI."""

    def __init__(self, sink: Optional[ProgressSink], weights):
        self._sink = sink
        self._last = 0.0
        total = float(sum(weights.values()))
        self._start, acc = {}, 0.0
        for name, w in weights.items():
            self._start[name] = (acc / total, w / total)
            acc += w

    def callback(self, stage: str):
        """A core progress callback for one stage; it returns False once the sink asked to stop."""
        start, span = self._start[stage]

        def report(fraction: float, message: str = "") -> bool:
            # Never backwards, even if a stage's own fraction restarts.
            self._last = max(self._last, start + span * min(max(float(fraction), 0.0), 1.0))
            if self._sink is not None and self._sink(self._last, message or stage) is False:
                self.stopped = True
            return not self.stopped

        return report

    stopped = False  #: the sink returned False: the import stops at the next stage boundary

    def done(self, stage: str) -> None:
        """Ends a stage; raises core.Cancelled when the sink has asked to stop (the stages
        without a progress callback of their own stop here)."""
        self.callback(stage)(1.0, stage)
        if self.stopped:
            raise core.Cancelled("import cancelled after %s" % stage.lower())


def auto_point_radius(positions: np.ndarray) -> float:
    """A display radius of about half the typical point spacing of a surface scan.

    A scanned surface of bounding-box diagonal d carries N points on an area of roughly d^2/2,
    so neighbors sit about d / sqrt(2 N) apart; half of that is the radius returned."""
    n = len(positions)
    if n == 0:
        return 0.01
    d = float(np.linalg.norm(positions.max(axis=0) - positions.min(axis=0)))
    if not np.isfinite(d) or d <= 0.0:
        return 0.01
    return 0.5 * d / np.sqrt(2.0 * n)


def prepare_cloud(path: str, opts: ImportOptions, progress: Optional[ProgressSink] = None) -> PreparedCloud:
    """Reads ``path`` and applies the options, all in the native core.

    Raises core.InfermodError (unreadable file, bad parameter), ValueError (arguments, or
    nothing left after clean-up) or core.NativeModuleError (the binary did not load)."""
    if opts.k < 3:
        raise ValueError("k (neighbors) must be at least 3, got %d" % opts.k)
    if opts.voxel_size < 0.0:
        raise ValueError("voxel size must be 0 (off) or positive, got %g" % opts.voxel_size)
    stages = _Stages(progress, {"Reading": 2, "Down-sampling": 1, "Removing outliers": 2,
                                "Estimating normals": 3, "Orienting normals": 2})
    t0 = time.perf_counter()

    cloud = core.read_point_cloud(path)
    stages.done("Reading")
    points_read = len(cloud)
    if points_read == 0:
        raise ValueError("%s holds no points" % path)
    p, n, c = cloud.positions, cloud.normals, cloud.colors

    if opts.voxel_size > 0.0:
        p, n, c = core.voxel_downsample(p, opts.voxel_size, normals=n, colors=c)
    stages.done("Down-sampling")

    if opts.remove_outliers:
        keep = core.statistical_inliers(p, k=opts.k, std_ratio=opts.outlier_std_ratio)
        if len(keep) == 0:
            raise ValueError("outlier removal left no points (k=%d, std ratio=%g)" % (opts.k, opts.outlier_std_ratio))
        p = p[keep]
        n = None if n is None else n[keep]
        c = None if c is None else c[keep]
    stages.done("Removing outliers")

    source = "file" if n is not None else "none"
    if n is None and opts.estimate_normals and len(p) <= opts.k:
        source = "none (%d points are too few for k=%d)" % (len(p), opts.k)  # import them anyway
    elif n is None and opts.estimate_normals:
        # orient="auto" done as two calls, so each gets its own stretch of the progress bar:
        # towards the file's viewpoint when it records one (a PCD sensor origin), else by
        # propagation over the neighbor graph.
        n = core.estimate_normals(p, k=opts.k, orient="none", progress=stages.callback("Estimating normals"))
        stages.done("Estimating normals")
        if cloud.viewpoint is not None:
            n = core.orient_normals_towards(p, n, cloud.viewpoint)
            source = "estimated (viewpoint)"
        else:
            n = core.orient_normals_by_propagation(p, n, k=opts.k, progress=stages.callback("Orienting normals"))
            source = "estimated (propagation)"
    stages.done("Estimating normals")
    stages.done("Orienting normals")

    def contiguous(a):
        return None if a is None else np.ascontiguousarray(a, dtype=np.float32)

    return PreparedCloud(positions=contiguous(p), normals=contiguous(n), colors=contiguous(c),
                         normals_source=source, points_read=points_read,
                         dropped_invalid=int(cloud.dropped_invalid), format=cloud.format,
                         seconds=time.perf_counter() - t0,
                         viewpoint=None if cloud.viewpoint is None else tuple(float(x) for x in cloud.viewpoint))
