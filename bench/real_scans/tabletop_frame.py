"""Reading the tabletop RGB-D frames of ../shared/data/tabletop and checking a posed template
against them, with numpy only (the test tests/python/test_tabletop_references.py uses the same
arithmetic; Open3D is for bench/ tools only).

The frame PLYs are back-projected depth images: binary little-endian vertices x y z (float32,
metres, camera frame: x right, y down, z forward), red green blue (uint8) and u v (uint16, the
pixel column and row the point came from). Only pixels with a depth are stored. The header's
comment gives the intrinsics; fit_intrinsics() measures them again from x/z and y/z against u, v.
"""
import os
import re

import numpy as np

WIDTH, HEIGHT = 640, 480
CROP_Z = 1.5  # metres: the room behind the table is farther


def read_frame(path):
    """Returns a dict: xyz (N,3) float64, rgb (N,3) uint8, uv (N,2) int, header_intrinsics
    (fx, fy, cx, cy) or None, and the organized depth image z_image (H, W) with 0 where empty
    and index_image (H, W) with -1 where empty."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii")
    count = int(re.search(r"element vertex (\d+)", header).group(1))
    props = re.findall(r"property (\w+) (\w+)", header)
    expected = [("float", "x"), ("float", "y"), ("float", "z"), ("uchar", "red"), ("uchar", "green"),
                ("uchar", "blue"), ("ushort", "u"), ("ushort", "v")]
    if props != expected or "binary_little_endian" not in header:
        raise ValueError("%s: unexpected PLY layout %s" % (path, props))
    dtype = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"), ("b", "u1"),
                      ("u", "<u2"), ("v", "<u2")])
    arr = np.frombuffer(data, dtype=dtype, count=count, offset=end)
    xyz = np.stack([arr["x"], arr["y"], arr["z"]], axis=1).astype(np.float64)
    rgb = np.stack([arr["r"], arr["g"], arr["b"]], axis=1)
    uv = np.stack([arr["u"], arr["v"]], axis=1).astype(np.int64)
    m = re.search(r"intrinsics fx ([\d.]+) fy ([\d.]+) cx ([\d.]+) cy ([\d.]+)", header)
    intr = tuple(float(g) for g in m.groups()) if m else None
    z_image = np.zeros((HEIGHT, WIDTH))
    index_image = -np.ones((HEIGHT, WIDTH), dtype=np.int64)
    z_image[uv[:, 1], uv[:, 0]] = xyz[:, 2]
    index_image[uv[:, 1], uv[:, 0]] = np.arange(count)
    return {"xyz": xyz, "rgb": rgb, "uv": uv, "header_intrinsics": intr,
            "z_image": z_image, "index_image": index_image}


def fit_intrinsics(xyz, uv):
    """Least-squares fit of u = fx x/z + cx and v = fy y/z + cy over every point; returns
    (fx, fy, cx, cy) and the RMS pixel residuals (ru, rv)."""
    a = xyz[:, 0] / xyz[:, 2]
    b = xyz[:, 1] / xyz[:, 2]
    A = np.stack([a, np.ones_like(a)], axis=1)
    (fx, cx), *_ = np.linalg.lstsq(A, uv[:, 0].astype(float), rcond=None)
    B = np.stack([b, np.ones_like(b)], axis=1)
    (fy, cy), *_ = np.linalg.lstsq(B, uv[:, 1].astype(float), rcond=None)
    ru = np.sqrt(np.mean((fx * a + cx - uv[:, 0]) ** 2))
    rv = np.sqrt(np.mean((fy * b + cy - uv[:, 1]) ** 2))
    return (float(fx), float(fy), float(cx), float(cy)), (float(ru), float(rv))


def read_obj(path):
    """Vertices (V,3) and triangles (F,3) of a Wavefront OBJ (v and f lines; f may hold v/vt/vn;
    polygons are fanned into triangles)."""
    verts, tris, polys = [], [], []
    with open(path) as f:
        lines = f.read().splitlines()
    vlines = [ln[2:] for ln in lines if ln.startswith("v ")]
    verts = np.array(" ".join(vlines).split(), dtype=np.float64).reshape(len(vlines), -1)[:, :3]
    for ln in lines:
        if ln.startswith("f "):
            toks = ln.split()[1:]
            (tris if len(toks) == 3 else polys).append([int(t.split("/")[0]) for t in toks])
    faces = [t for t in tris]
    for idx in polys:
        faces.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    faces = np.asarray(faces, dtype=np.int64)
    faces = np.where(faces > 0, faces - 1, len(verts) + faces)
    return verts, faces


def sample_mesh(verts, faces, count, seed=0):
    """count points uniformly by area on the mesh and the faces' unit normals at them."""
    rng = np.random.default_rng(seed)
    tri = verts[faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    normals = cross / np.maximum(2 * area[:, None], 1e-30)
    fid = rng.choice(len(faces), size=count, p=area / area.sum())
    r1 = np.sqrt(rng.random(count))
    r2 = rng.random(count)
    p = (1 - r1)[:, None] * tri[fid, 0] + (r1 * (1 - r2))[:, None] * tri[fid, 1] + (r1 * r2)[:, None] * tri[fid, 2]
    return p, normals[fid]


def transform(pose, p):
    return p @ pose[:3, :3].T + pose[:3, 3]


def project(intr, p):
    fx, fy, cx, cy = intr
    return fx * p[:, 0] / p[:, 2] + cx, fy * p[:, 1] / p[:, 2] + cy


def render_depth(intr, verts_cam, faces, width=WIDTH, height=HEIGHT):
    """Z-buffer of a posed mesh (camera frame) at the image's pixel centers: depth (H,W), inf
    where the mesh does not cover the pixel. Plain numpy rasterization, one triangle bounding box
    at a time in vectorized chunks."""
    fx, fy, cx, cy = intr
    zbuf = np.full((height, width), np.inf)
    z = verts_cam[:, 2]
    u = fx * verts_cam[:, 0] / z + cx
    v = fy * verts_cam[:, 1] / z + cy
    return _raster(u, v, z, faces, zbuf)


def _raster(u, v, z, faces, zbuf):
    height, width = zbuf.shape
    U = u[faces]; V = v[faces]; Z = z[faces]
    umin = np.clip(np.floor(U.min(1)).astype(int), 0, width - 1)
    umax = np.clip(np.ceil(U.max(1)).astype(int), 0, width - 1)
    vmin = np.clip(np.floor(V.min(1)).astype(int), 0, height - 1)
    vmax = np.clip(np.ceil(V.max(1)).astype(int), 0, height - 1)
    keep = (Z.min(1) > 0) & (umax >= umin) & (vmax >= vmin)
    # Triangles of these meshes are small (a few pixels): group them by bounding-box size and
    # test every pixel of a fixed-size box at once.
    bw = umax - umin + 1
    bh = vmax - vmin + 1
    for size in np.unique(np.maximum(bw, bh)[keep]):
        sel = np.nonzero(keep & (np.maximum(bw, bh) == size))[0]
        for start in range(0, len(sel), 20000):
            s = sel[start:start + 20000]
            du, dv = np.meshgrid(np.arange(size), np.arange(size))
            pu = umin[s, None] + du.ravel()[None, :]
            pv = vmin[s, None] + dv.ravel()[None, :]
            x = pu + 0.0
            y = pv + 0.0
            u0, u1, u2 = U[s, 0:1], U[s, 1:2], U[s, 2:3]
            v0, v1, v2 = V[s, 0:1], V[s, 1:2], V[s, 2:3]
            den = (v1 - v2) * (u0 - u2) + (u2 - u1) * (v0 - v2)
            den = np.where(np.abs(den) < 1e-12, 1e-12, den)
            w0 = ((v1 - v2) * (x - u2) + (u2 - u1) * (y - v2)) / den
            w1 = ((v2 - v0) * (x - u2) + (u0 - u2) * (y - v2)) / den
            w2 = 1 - w0 - w1
            inside = (w0 >= 0) & (w1 >= 0) & (w2 >= 0) & (pu < width) & (pv < height)
            # perspective-correct depth: interpolate 1/z
            iz = w0 / Z[s, 0:1] + w1 / Z[s, 1:2] + w2 / Z[s, 2:3]
            depth = 1.0 / np.maximum(iz, 1e-12)
            ii = np.nonzero(inside)
            flat = pv[ii] * width + pu[ii]
            d = depth[ii]
            order = np.argsort(-d)  # write far first so the nearest wins
            zflat = zbuf.ravel()
            np.minimum.at(zflat, flat[order], d[order])
    return zbuf


def nearest_frame_distance(frame, intr, pts, window=6):
    """Distance from each camera-frame point to the nearest frame point among the pixels within
    +-window of its projection (inf when none). With window 6 at the objects' depths (0.5-1.0 m,
    fx 613) the window spans at least 6/613*0.5 = 4.9 mm sideways, so every frame point within
    about 5 mm is seen."""
    xyz = frame["xyz"]
    idx_img = frame["index_image"]
    u, v = project(intr, pts)
    ui = np.rint(u).astype(int)
    vi = np.rint(v).astype(int)
    off = np.arange(-window, window + 1)
    uu = ui[:, None, None] + off[None, None, :]
    vv = vi[:, None, None] + off[None, :, None]
    ok = (uu >= 0) & (uu < WIDTH) & (vv >= 0) & (vv < HEIGHT)
    j = np.where(ok, idx_img[np.clip(vv, 0, HEIGHT - 1), np.clip(uu, 0, WIDTH - 1)], -1).reshape(len(pts), -1)
    d = np.linalg.norm(xyz[np.maximum(j, 0)] - pts[:, None, :], axis=2)
    d[j < 0] = np.inf
    return d.min(axis=1) if len(pts) else np.zeros(0)


def visible_samples(frame, intr, pose, verts, faces, samples, normals, occlusion_margin=0.01):
    """Which template samples (template coordinates) the camera at the origin sees once posed:
    facing the camera, not hidden by the model itself (within 3 mm of its own z-buffer at that
    pixel) and not hidden by something else in front (the frame's depth at that pixel is not more
    than occlusion_margin nearer than the sample). Returns (posed samples, camera_facing mask,
    self_unhidden mask, unoccluded mask)."""
    p = transform(pose, samples)
    n = normals @ pose[:3, :3].T
    facing = np.einsum("ij,ij->i", n, p) < 0
    vc = transform(pose, verts)
    zbuf = render_depth(intr, vc, faces)
    u, v = project(intr, p)
    ui = np.clip(np.rint(u).astype(int), 0, WIDTH - 1)
    vi = np.clip(np.rint(v).astype(int), 0, HEIGHT - 1)
    inimg = (u >= 0) & (u < WIDTH) & (v >= 0) & (v < HEIGHT)
    self_ok = inimg & (p[:, 2] <= zbuf[vi, ui] + 0.003)
    fz = frame["z_image"][vi, ui]
    unocc = inimg & ~((fz > 0) & (fz < p[:, 2] - occlusion_margin))
    return p, facing, self_ok, unocc
