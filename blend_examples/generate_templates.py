"""Templates for Generate (dissertation Ch. IV, Figs. 39, 48-50), built with numpy only so the
Blender example script, the benchmark and tests share them: the block, a brick with studs, a
pipe, a block with a swappable peg and flat patch, and a pallet board with feet. Each returns
(vertices (V, 3) float32, faces (F, 3) int32, annotations dict in the sidecar format of
docs/formats.md).
"""
import numpy as np


def lattice_box(size, cells, warp=None):
    """Closed box [0, size] with a lattice of cells[k] quads along axis k on its faces (two
    triangles per quad, counter-clockwise seen from outside); warp(p) may move each vertex."""
    ids, verts, faces = {}, [], []
    size = [float(s) for s in size]

    def vid(c):
        if c not in ids:
            ids[c] = len(verts)
            p = np.array([size[k] * c[k] / cells[k] for k in range(3)])
            verts.append(warp(p) if warp else p)
        return ids[c]

    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            for i in range(cells[a]):
                for j in range(cells[b]):
                    def corner(di, dj):
                        c = [0, 0, 0]
                        c[axis] = cells[axis] if side else 0
                        c[a], c[b] = i + di, j + dj
                        return vid(tuple(c))
                    v00, v10, v11, v01 = corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)
                    faces += [[v00, v10, v11], [v00, v11, v01]] if side else [[v00, v11, v10], [v00, v01, v11]]
    return np.array(verts, np.float32), np.array(faces, np.int32)


def _ids(mask):
    return np.flatnonzero(mask).astype(int).tolist()


def _slab(v, lo, hi, axis=0, eps=1e-5):
    return _ids((v[:, axis] >= lo - eps) & (v[:, axis] <= hi + eps))


def block():
    """The dissertation's block (Fig. 50): 2 x 1 x 1, the middle unit repeatable."""
    v, f = lattice_box((2, 1, 1), (16, 8, 8))
    return v, f, {"axis": "x", "repeat": _slab(v, 0.5, 1.5), "interchange": {}}


def _raise_squares(squares, height, top):
    """warp raising the top face's vertices strictly inside each (x0, y0, w) square by height."""
    def warp(p):
        if p[2] > top - 1e-9:
            for x0, y0, w in squares:
                if x0 + 1e-9 < p[0] < x0 + w - 1e-9 and y0 + 1e-9 < p[1] < y0 + w - 1e-9:
                    return p + np.array([0.0, 0.0, height])
        return p
    return warp


def brick():
    """A 4 x 2 x 1.2 brick with a row of studs on top (one stud per repeat unit of length 1)."""
    squares = [(0.25 + k, 0.75, 0.5) for k in range(4)]  # (x0, y0, side) of each 0.5 x 0.5 stud
    v, f = lattice_box((4, 2, 1.2), (32, 16, 8), _raise_squares(squares, 0.3, 1.2))
    return v, f, {"axis": "x", "repeat": _slab(v, 1.0, 2.0), "interchange": {}}


def pipe(length=3.0, outer=0.5, inner=0.3, rings=24, segments=32):
    """A straight pipe along x (annulus cross-section, genus 1), the middle third repeatable."""
    verts, faces = [], []
    ang = 2 * np.pi * np.arange(segments) / segments
    for i in range(rings + 1):
        x = length * i / rings
        for r in (outer, inner):
            for a in ang:
                verts.append((x, r * np.cos(a), r * np.sin(a)))

    def o(i, k):
        return (2 * i) * segments + k % segments

    def n(i, k):
        return (2 * i + 1) * segments + k % segments
    for i in range(rings):
        for k in range(segments):
            faces += [[o(i, k), o(i + 1, k), o(i + 1, k + 1)], [o(i, k), o(i + 1, k + 1), o(i, k + 1)]]
            faces += [[n(i, k), n(i + 1, k + 1), n(i + 1, k)], [n(i, k), n(i, k + 1), n(i + 1, k + 1)]]
    for k in range(segments):  # end caps (annuli)
        faces += [[o(0, k), o(0, k + 1), n(0, k + 1)], [o(0, k), n(0, k + 1), n(0, k)]]
        faces += [[o(rings, k), n(rings, k + 1), o(rings, k + 1)], [o(rings, k), n(rings, k), n(rings, k + 1)]]
    v = np.array(verts, np.float32)
    f = np.array(faces, np.int32)[:, [0, 2, 1]]  # the loops above wind inward; flip to outward
    return v, f, {"axis": "x", "repeat": _slab(v, 1.0, 2.0), "interchange": {}}


def pegged_block():
    """The block with two interchangeable parts on top (Fig. 39): a peg and a flat patch of the
    same footprint, both inside the repeat unit, so every repetition picks one of the two for
    each place."""
    squares = [(0.55, 0.3, 0.4)]  # the peg; the flat patch is the same square at x0 = 1.05
    v, f = lattice_box((2, 1, 1), (40, 20, 10), _raise_squares(squares, 0.25, 1.0))

    def patch(x0, w=0.4, y0=0.3):
        return _ids((v[:, 2] > 1 - 1e-5) & (v[:, 0] >= x0 - 1e-5) & (v[:, 0] <= x0 + w + 1e-5) &
                    (v[:, 1] >= y0 - 1e-5) & (v[:, 1] <= y0 + w + 1e-5))
    return v, f, {"axis": "x", "repeat": _slab(v, 0.5, 1.5), "interchange": {"top": [patch(0.55), patch(1.05)]}}


def pallet_board():
    """A pallet deck board 4 x 1 x 0.2 on three feet (0.5 x 1 x 0.3, at the ends and the
    middle), built as one closed lattice with the feet pushed down; the middle foot's unit repeats."""
    feet = [(0.0, 0.5), (1.75, 2.25), (3.5, 4.0)]

    def warp(p):
        if p[2] < 1e-9:
            for a, b in feet:
                if a - 1e-9 <= p[0] <= b + 1e-9:
                    return p + np.array([0.0, 0.0, -0.3])
        return p
    v, f = lattice_box((4, 1, 0.2), (32, 8, 2), warp)
    return v, f, {"axis": "x", "repeat": _slab(v, 1.25, 2.75), "interchange": {}}


TEMPLATES = {"block": block, "brick": brick, "pipe": pipe, "pegged_block": pegged_block, "pallet_board": pallet_board}
