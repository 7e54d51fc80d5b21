"""Tiling (docs/tiling.md): a cloud too large for one job cut into overlapping tiles, and the
tile jobs' finds merged, as `infermod tile` and `infermod merge` do with files."""
from __future__ import annotations

import numpy as np

from . import native


def safe_tile_overlap(largest_template_diameter: float) -> float:
    """The overlap that keeps every find honest for templates up to this diameter (1.5 x)."""
    return native().safe_tile_overlap(float(largest_template_diameter))


def tile_cloud(positions, overlap: float, tiles: int = 0, max_points: int = 2_000_000) -> dict:
    """Cuts the cloud's box by halving the fullest tile's longest side until every core holds at
    most max_points points, or until there are ``tiles`` tiles (when > 0). positions: (N, 3).
    overlap: the margin grown around each core (a length; safe_tile_overlap gives it).

    Returns {"box": (min, max), "overlap": float, "tiles": [{"core": (min, max), "bounds":
    (min, max), "points": int32 indices of the points in bounds, "core_points": int}]}. Raises
    InfermodError for an empty cloud or an overlap that is not positive."""
    p = np.ascontiguousarray(positions, dtype=np.float32)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError("positions: expected an (N, 3) array, got shape %s" % (p.shape,))
    return native().tile_cloud(p, float(overlap), int(tiles), int(max_points))


def merge_results(box, cores, finds, extents, duplicate_distance: float = 0.25) -> dict:
    """The tile jobs' finds made one: a find is kept only from the tile whose core holds its
    center (the posed template's box center), and of kept finds closer than duplicate_distance
    of the smaller diameter the higher score stays.

    box: the cloud's (min, max); cores: per tile (min, max); finds: per tile a list of
    (template, 4x4 pose, score); extents: {template: ((cx, cy, cz), diameter)} of each
    template's bounding box in its own coordinates. Returns {"kept": [(tile, index)],
    "outside_core": int, "duplicates": int}."""
    return native().merge_results(box, list(cores), [list(f) for f in finds], dict(extents), float(duplicate_distance))
