"""Mesh checks shared by the benchmarks and tests (numpy; distances need Open3D, dihedrals SciPy)."""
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


def sample_surface(v, f, count, rng):
    """count area-weighted random points on the triangles f of vertices v."""
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    pick = rng.choice(len(f), size=count, p=area / area.sum())
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    return (1 - s)[:, None] * a[pick] + (s * (1 - r2))[:, None] * b[pick] + (s * r2)[:, None] * c[pick]


def surface_distances(v1, f1, v2, f2, rng, samples):
    """Distances of samples on surface 1 to surface 2 and back (exact point-to-triangle
    distances, Open3D's RaycastingScene)."""
    import open3d as o3d

    def dist(points, v, f):
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(np.asarray(v, np.float32)), o3d.core.Tensor(np.asarray(f, np.uint32)))
        return scene.compute_distance(o3d.core.Tensor(points.astype(np.float32))).numpy()

    v1, v2 = np.asarray(v1, np.float64), np.asarray(v2, np.float64)
    return dist(sample_surface(v1, f1, samples, rng), v2, f2), dist(sample_surface(v2, f2, samples, rng), v1, f1)


def edge_turns(v, f):
    """(midpoints, normal turns in degrees) of the edges shared by two faces."""
    v = np.asarray(v, np.float64)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    fn /= np.maximum(np.linalg.norm(fn, axis=1), 1e-300)[:, None]
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(len(f)), 3)
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, owner = key[order], owner[order]
    i = np.flatnonzero((key[1:] == key[:-1]).all(axis=1))
    turn = np.degrees(np.arccos(np.clip((fn[owner[i]] * fn[owner[i + 1]]).sum(axis=1), -1, 1)))
    return 0.5 * (v[key[i, 0]] + v[key[i, 1]]), turn


def dihedrals(v, f, probes, radius):
    """Per probe: 180 minus the largest normal turn over the two-face edges within radius
    (180: no edge there, the corner rounded away)."""
    from scipy.spatial import cKDTree

    mid, turn = edge_turns(v, f)
    tree = cKDTree(mid)
    out = []
    for p in probes:
        near = tree.query_ball_point(p, radius)
        out.append(180.0 - (turn[near].max() if near else 0.0))
    return np.array(out)
