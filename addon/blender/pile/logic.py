"""Pure pile logic: no bpy, numpy only, so it can be tested and reasoned about on its own."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import List, Sequence

import numpy as np

#: Unreal Engine's convention for convex collision meshes: ``UCX_<render mesh name>_NN``.
#: Unreal's FBX/glTF importers (and Godot's, with an import script) pick these up as the
#: collision of the mesh they name. The pieces are separate nodes, parented to the render node.
COLLISION_PREFIX = "UCX_"


def collision_piece_name(render_name: str, index: int) -> str:
    """``UCX_<render_name>_NN`` (NN zero-padded to two digits, 00 first), with every character
    but letters, digits and ``_`` of the name made ``_``: engines split node names on spaces
    and dots (Unreal's import turns them into ``_`` in the render mesh's name too)."""
    return "%s%s_%02d" % (COLLISION_PREFIX, re.sub(r"[^A-Za-z0-9_]", "_", render_name), index)


def speeds(prev: np.ndarray, cur: np.ndarray, radii: np.ndarray, dt: float) -> np.ndarray:
    """Per-body speed estimate in m/s from two stacks of 4x4 world matrices (N, 4, 4).

    Linear speed of the origin plus angular speed times the body's radius (so a body spinning
    in place counts as moving). ``radii`` (N,) in meters, ``dt`` seconds between the poses."""
    lin = np.linalg.norm(cur[:, :3, 3] - prev[:, :3, 3], axis=1)
    # rotation change R_cur R_prev^T; its angle from the trace (scale removed column-wise)
    def rot(m):
        r = m[:, :3, :3]
        return r / np.maximum(np.linalg.norm(r, axis=1, keepdims=True), 1e-12)
    rel = np.einsum("nij,nkj->nik", rot(cur), rot(prev))
    cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) * 0.5, -1.0, 1.0)
    ang = np.arccos(cos)
    return (lin + ang * radii) / dt


@dataclass
class RestTracker:
    """"At rest" = every body's speed under ``threshold`` (m/s) for ``frames`` frames in a row."""
    threshold: float
    frames: int
    calm: int = 0
    last_max_speed: float = float("inf")
    last_fastest: int = -1

    def update(self, frame_speeds: np.ndarray) -> bool:
        self.last_max_speed = float(np.max(frame_speeds)) if len(frame_speeds) else 0.0
        self.last_fastest = int(np.argmax(frame_speeds)) if len(frame_speeds) else -1
        self.calm = self.calm + 1 if self.last_max_speed < self.threshold else 0
        return self.calm >= self.frames


def batches(count: int, batch_size: int) -> List[range]:
    """Indices 0..count-1 in batches of ``batch_size`` (0 or >= count: one batch)."""
    if batch_size <= 0 or batch_size >= count:
        return [range(count)] if count else []
    return [range(i, min(i + batch_size, count)) for i in range(0, count, batch_size)]


def drop_offsets(sizes: Sequence[float], jitter: float, seed: int) -> np.ndarray:
    """(N, 2) xy offsets for one batch: a square grid of cells as wide as the largest object,
    centered on the heap, plus a seeded jitter of up to ``jitter`` times the cell size."""
    n = len(sizes)
    if n == 0:
        return np.zeros((0, 2))
    cell = float(max(sizes)) * 1.05
    side = int(np.ceil(np.sqrt(n)))
    ij = np.array([(i % side, i // side) for i in range(n)], dtype=np.float64)
    rows = int(np.ceil(n / side))
    ij -= np.array([(side - 1) / 2.0, (rows - 1) / 2.0])
    rng = np.random.default_rng(seed)
    return ij * cell + rng.uniform(-1.0, 1.0, size=(n, 2)) * jitter * cell


def random_rotations(n: int, seed: int) -> np.ndarray:
    """(N, 3) Euler XYZ angles of uniformly random rotations (seeded)."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    # quaternion -> XYZ Euler (Blender's convention: R = Rz Ry Rx)
    ex = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    ey = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    ez = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([ex, ey, ez], axis=1)


@dataclass
class PileResult:
    """What a pile/settle/push run did (kept on the operator module for tests and the UI)."""
    frames: int = 0
    at_rest: bool = False
    max_speed: float = float("inf")
    fastest: str = ""  # the fastest object at the end
    batches: int = 0
    decomposed: List[str] = field(default_factory=list)
    fell_back: List[str] = field(default_factory=list)
    seconds: float = 0.0
