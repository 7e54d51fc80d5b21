"""Mesh checks shared by the generate benchmark and tests (numpy only)."""
import numpy as np


def exact_self_intersections(v, f):
    """Number of mesh edges that cross a face they do not touch, found in double precision:
    the crossing must lie strictly inside the edge and the face (relative margins 1e-9) and
    coplanar pairs are skipped. Candidate pairs come from a hash grid with cells of 1.5 x the
    longest edge (an edge crossing a face has its midpoint within that of the face's centroid).

    infermod's Embree-based count (float32 rays) reports false positives on flat,
    near-coplanar regions (a clean template merely rotated by 0.3 rad gets dozens); this is the
    check that decides."""
    V = np.asarray(v, np.float64)
    F = np.asarray(f, np.int64)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    cell = 1.5 * float(np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1).max())
    lo = V.min(axis=0)
    tkey = np.floor((V[F].mean(axis=1) - lo) / cell).astype(np.int64)
    ekey = np.floor((0.5 * (V[E[:, 0]] + V[E[:, 1]]) - lo) / cell).astype(np.int64)
    dims = np.maximum(tkey.max(axis=0), ekey.max(axis=0)) + 3
    flat = lambda k: ((k[:, 0] + 1) * dims[1] + (k[:, 1] + 1)) * dims[2] + (k[:, 2] + 1)
    order = np.argsort(flat(tkey), kind="stable")
    tsorted = flat(tkey)[order]
    crossing = set()
    for ecell in np.unique(flat(ekey)):
        es = E[flat(ekey) == ecell]
        k = np.array(np.unravel_index(ecell, dims)) - 1
        tris = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    c = flat((k + [dx, dy, dz])[None, :])[0]
                    a, b = np.searchsorted(tsorted, c), np.searchsorted(tsorted, c, side="right")
                    tris.append(order[a:b])
        ts = F[np.concatenate(tris)]
        if len(ts) == 0:
            continue
        ei = np.repeat(np.arange(len(es)), len(ts))
        ti = np.tile(np.arange(len(ts)), len(es))
        ea, eb = es[ei, 0], es[ei, 1]
        t3 = ts[ti]
        keep = ~np.any((t3 == ea[:, None]) | (t3 == eb[:, None]), axis=1)
        ea, eb, t3 = ea[keep], eb[keep], t3[keep]
        p, d = V[ea], V[eb] - V[ea]
        A, B, C = V[t3[:, 0]], V[t3[:, 1]], V[t3[:, 2]]
        e1, e2 = B - A, C - A
        h = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, h)
        ok = np.abs(det) > 1e-12 * np.linalg.norm(d, axis=1) * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
        dd = np.where(ok, det, 1.0)
        s_ = p - A
        u = np.einsum("ij,ij->i", s_, h) / dd
        q = np.cross(s_, e1)
        w = np.einsum("ij,ij->i", q, d) / dd
        t = np.einsum("ij,ij->i", e2, q) / dd
        hit = ok & (u > 1e-9) & (w > 1e-9) & (u + w < 1 - 1e-9) & (t > 1e-9) & (t < 1 - 1e-9)
        crossing.update(zip(ea[hit].tolist(), eb[hit].tolist()))
    return len(crossing)
