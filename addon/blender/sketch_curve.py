"""Grease Pencil strokes as Generate curves: the dissertation's sketch parameterisation (Ch. IV,
Fig. 41), where the user draws the curve the new object follows instead of building it from
control points.

A stroke is what a hand drew: hundreds of points with a tremor between them, and every kink of
that tremor would be a joint the template must bend around. The stroke is therefore simplified
(Ramer-Douglas-Peucker) to a tolerance the caller derives from the template: a hand-drawn L comes
out as its three corners, like a poly curve, and a drawn arc as straight runs that the core can
fit when the arc is not tighter than the template's cross-section (the core's error then names
the place as a share of the stroke). Blender 3.x-4.2 (GPENCIL objects, stroke points `co`) and
4.3+ (GREASEPENCIL, drawings with point `position`) are both read.
"""
import numpy as np

#: Object types of Grease Pencil: before Blender 4.3 and from it on.
SKETCH_TYPES = ('GPENCIL', 'GREASEPENCIL')


def is_sketch(ob):
    return ob is not None and ob.type in SKETCH_TYPES


def _layer_matrix(layer):
    m = getattr(layer, "matrix_local", None)  # 4.3+
    if m is None:
        m = getattr(layer, "matrix_layer", None)  # 2.93-4.2
    return np.array(m, dtype=np.float64) if m is not None else np.eye(4)


def _frame_at(layer, frame_now):
    """The layer's keyframe shown at frame_now: the last one at or before it, else the first."""
    frames = list(layer.frames)
    if not frames:
        return None
    shown = [f for f in frames if f.frame_number <= frame_now]
    return max(shown, key=lambda f: f.frame_number) if shown else min(frames, key=lambda f: f.frame_number)


def _strokes(frame):
    if hasattr(frame, "drawing"):  # 4.3+
        return [np.array([tuple(p.position) for p in s.points], dtype=np.float64).reshape(-1, 3)
                for s in frame.drawing.strokes]
    return [np.array([tuple(p.co) for p in s.points], dtype=np.float64).reshape(-1, 3) for s in frame.strokes]


def _length(p):
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def stroke_points(ob, frame_now):
    """World-space points of the longest stroke shown at frame_now on any visible layer."""
    world = np.array(ob.matrix_world, dtype=np.float64)
    best, best_length = None, 0.0
    for layer in ob.data.layers:
        if layer.hide:
            continue
        frame = _frame_at(layer, frame_now)
        if frame is None:
            continue
        m = world @ _layer_matrix(layer)
        for p in _strokes(frame):
            if len(p) == 0:
                continue
            p = p @ m[:3, :3].T + m[:3, 3]
            length = _length(p)
            if best is None or length > best_length:
                best, best_length = p, length
    if best is None or best_length <= 0.0:
        raise ValueError("Grease Pencil object '%s' has no stroke with a length at frame %d; draw the curve "
                         "the new object should follow" % (ob.name, frame_now))
    return best


def simplified(points, tolerance):
    """Indices of the points Ramer-Douglas-Peucker keeps: every dropped point lies within
    tolerance of the straight run that replaces it."""
    keep = np.zeros(len(points), dtype=bool)
    keep[[0, -1]] = True
    spans = [(0, len(points) - 1)]
    while spans:
        a, b = spans.pop()
        if b - a < 2:
            continue
        d = points[b] - points[a]
        rel = points[a + 1:b] - points[a]
        length = np.linalg.norm(d)
        off = np.linalg.norm(np.cross(rel, d / length), axis=1) if length > 0 else np.linalg.norm(rel, axis=1)
        k = int(np.argmax(off))
        if off[k] > tolerance:
            keep[a + 1 + k] = True
            spans += [(a, a + 1 + k), (a + 1 + k, b)]
    return np.flatnonzero(keep)


def sketch_polyline(ob, tolerance, frame_now):
    """(points (N, 3) in world space, tilt (N,), where (N,)) of the object's longest stroke, as
    curve_polyline gives them for a curve; where is the share of the stroke's length, 0 to 1."""
    if not tolerance > 0.0:
        raise ValueError("sketch tolerance must be > 0")
    p = stroke_points(ob, frame_now)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    keep = simplified(p, tolerance)
    return p[keep], np.zeros(len(keep)), along[keep] / along[-1]
