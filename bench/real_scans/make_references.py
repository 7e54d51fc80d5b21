"""Remake the reference poses of the YCB objects in the two real tabletop RGB-D frames.

    .venv/bin/python bench/real_scans/make_references.py [--frames 000000 000002]
        [--overlays /work/notes/tabletop_overlays] [--truth bench/real_scans/truth]

For each object listed in OBJECTS below (the YCB templates seen in the color image):
  1. segment: the frame points whose pixels lie in the object's image box, more than 4 mm above
     the table plane (RANSAC on the frame cropped at z < 1.5 m), optionally of the object's
     colors; the largest connected piece;
  2. search: many starting rotations (random, seeded) with the template's center placed behind
     the segment's centroid along the viewing ray; each start gets a short trimmed
     point-to-plane ICP of the template's camera-facing samples onto the segment; starts are
     scored on the whole frame (samples within 5 mm of a frame point, minus samples where the
     camera saw through the model);
  3. refine the best start: trimmed point-to-plane ICP with shrinking distance bounds, of the
     posed template's camera-facing unhidden samples onto the segment's points (normals by
     PCA);
  4. measure: median distance of the object's frame points within 1 cm of the posed model to
     the model; the fraction of camera-facing unhidden samples with a frame point within 5 mm;
     the visible fraction of the whole surface; the gap between the model's lowest point and
     the table;
  5. overlay: the posed templates' z-buffered outlines and depth edges drawn on the color image
     (written outside the repository: the image's pixels are under a non-commercial licence).

Needs numpy, scipy (cKDTree) and PIL from .venv; not a runtime dependency of infermod.
"""
import argparse
import json
import os
import sys
import time

import numpy as np
from PIL import Image, ImageDraw
from scipy.spatial import cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import tabletop_frame as tf  # noqa: E402

REPO = os.path.dirname(os.path.dirname(HERE))
DATA = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))

TEMPLATES = {
    "cracker_box": "YcbCrackerBox.obj",
    "mustard_bottle": "YcbMustardBottle.obj",
    "power_drill": "YcbPowerDrill.obj",
    "tomato_soup_can": "YcbTomatoSoupCan.obj",
    "potted_meat_can": "YcbPottedMeatCan.obj",
}

SYMMETRY = {
    "cracker_box": "discrete in shape: 180 degree turns about the box's three axes. The depth does not tell the "
                   "reference from its turn about the box's thinnest axis (upside down, the same face to the camera; "
                   "see alternatives[0]); the reference is the one with the template's +z up, as the shape fixes for "
                   "the mustard bottle and the drill; the print is not in the template and was not used",
    "mustard_bottle": "nearly a 180 degree turn about the bottle's height axis in shape (an oval cross-section); the "
                      "depth favors the reference only slightly over that turn (alternatives[2])",
    "power_drill": "none: every 180 degree turn fits far worse (alternatives)",
    "tomato_soup_can": "continuous about the can's axis: the rotation about it is arbitrary in the reference (the "
                       "label is not in the template); the top-bottom flip (alternatives[0], [1]) also fits as well "
                       "within the noise, and the reference has the template's +z (the wider rim) up by convention "
                       "(UP_BY_CONVENTION in the tool); score with ADD-S or a symmetry-aware metric",
    "potted_meat_can": "a 180 degree turn about the template's principal axis 1 (alternatives[1]) fits as well as the "
                       "reference within the noise; the other turns fit worse",
}

# Image boxes (u0, v0, u1, v1) of the objects, read off the color images by eye.
OBJECTS = {
    "000000": [
        ("mustard_bottle", (250, 38, 320, 162)),
        ("power_drill", (306, 88, 455, 224)),
        ("cracker_box", (410, 148, 595, 330)),
        ("tomato_soup_can", (495, 312, 586, 414)),
        ("potted_meat_can", (20, 258, 125, 356)),
    ],
    "000002": [
        ("cracker_box", (190, 0, 330, 150)),
        ("mustard_bottle", (144, 66, 240, 210)),
        ("power_drill", (330, 94, 450, 204)),
        ("tomato_soup_can", (100, 128, 195, 238)),
        ("potted_meat_can", (100, 210, 205, 302)),
    ],
}


def rotation_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def random_rotations(n, seed):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)


def fit_table(xyz, seed=0, iterations=400, tol=0.006):
    """RANSAC plane of the cropped frame, normal pointing to the camera: (n, d) with n.x + d = 0."""
    rng = np.random.default_rng(seed)
    sub = xyz[rng.choice(len(xyz), min(len(xyz), 30000), replace=False)]
    best, best_count = None, -1
    for _ in range(iterations):
        a, b, c = sub[rng.choice(len(sub), 3, replace=False)]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-9:
            continue
        n /= np.linalg.norm(n)
        d = -n @ a
        count = np.sum(np.abs(sub @ n + d) < tol)
        if count > best_count:
            best, best_count = (n, d), count
    n, d = best
    inl = xyz[np.abs(xyz @ n + d) < tol]
    c = inl.mean(0)
    _, _, vt = np.linalg.svd(inl - c, full_matrices=False)
    n = vt[2]
    d = -n @ c
    if d < 0:  # camera (origin) on the positive side
        n, d = -n, -d
    return n, d


def local_table(frame, table, posed, ring=0.06, tol=0.01):
    """The table plane fitted again to the table points within `ring` of the posed model's
    footprint (the depth camera's table is not exactly one plane across the frame)."""
    n, d = table
    xyz = frame["xyz"]
    h = xyz @ n + d
    near = np.abs(h) < tol
    foot = posed[(posed @ n + d) < 0.02]
    if len(foot) == 0:
        return table
    lo, hi = foot.min(0) - ring, foot.max(0) + ring
    sel = near & np.all((xyz > lo) & (xyz < hi), axis=1)
    pts = xyz[sel]
    if len(pts) < 200:
        return table
    c = pts.mean(0)
    _, _, vt = np.linalg.svd(pts - c, full_matrices=False)
    m = vt[2] if vt[2] @ n > 0 else -vt[2]
    return m, -m @ c


def estimate_normals(pts, k=16):
    tree = cKDTree(pts)
    _, nb = tree.query(pts, k=min(k, len(pts)))
    q = pts[nb] - pts[nb].mean(1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", q, q)
    _, vec = np.linalg.eigh(cov)
    n = vec[:, :, 0]
    flip = np.einsum("ij,ij->i", n, pts) > 0
    n[flip] *= -1
    return n


def segment(frame, table, box, min_height=0.004, link=0.008):
    n, d = table
    xyz, uv = frame["xyz"], frame["uv"]
    u0, v0, u1, v1 = box
    sel = (uv[:, 0] >= u0) & (uv[:, 0] <= u1) & (uv[:, 1] >= v0) & (uv[:, 1] <= v1) & (xyz[:, 2] < tf.CROP_Z)
    h = xyz @ n + d
    sel &= h > min_height
    idx = np.nonzero(sel)[0]
    pts = xyz[idx]
    # connected pieces by a radius graph
    tree = cKDTree(pts)
    pairs = tree.query_pairs(link, output_type="ndarray")
    parent = np.arange(len(pts))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    for a, b in pairs:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    roots = np.array([find(i) for i in range(len(pts))])
    labels, counts = np.unique(roots, return_counts=True)
    biggest = labels[np.argmax(counts)]
    return idx[roots == biggest]


class Model:
    def __init__(self, name, path, count=6000, dense=40000):
        self.name = name
        self.path = path
        self.verts, self.faces = tf.read_obj(path)
        self.samples, self.normals = tf.sample_mesh(self.verts, self.faces, count, seed=1)
        self.dense, self.dense_normals = tf.sample_mesh(self.verts, self.faces, dense, seed=2)
        self.center = 0.5 * (self.verts.min(0) + self.verts.max(0))
        self.radius = 0.5 * np.linalg.norm(self.verts.max(0) - self.verts.min(0))
        self.diameter = float(np.max(np.linalg.norm(self.verts[:, None] - self.verts[None, ::40], axis=2)))


def point_to_plane_step(src, dst, dst_n, w=None):
    """Small-angle least squares: R, t minimizing sum w ((R src + t - dst) . n)^2."""
    A = np.hstack([np.cross(src, dst_n), dst_n])
    b = np.einsum("ij,ij->i", dst - src, dst_n)
    if w is not None:
        A = A * np.sqrt(w)[:, None]
        b = b * np.sqrt(w)
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    R = rotation_about(x[:3], np.linalg.norm(x[:3])) if np.linalg.norm(x[:3]) > 1e-12 else np.eye(3)
    return R, x[3:]


def icp(model, pose, tgt, tgt_n, tree, bounds, iters_each=10, trim=0.9, facing_only=True, contact=None,
        contact_share=0.2, full=None):
    """Trimmed point-to-plane ICP of the model's camera-facing samples onto the target points.
    bounds: the successive maximum correspondence distances. contact: a plane (n, d) the object
    rests on: the model's lowest samples (of `full`, the whole model's samples, within 2 mm of
    its lowest point) are pulled onto it, with contact_share of the data term's total weight."""
    pose = pose.copy()
    for bound in bounds:
        for _ in range(iters_each):
            p = tf.transform(pose, model.samples)
            if facing_only:
                nn = model.normals @ pose[:3, :3].T
                p = p[np.einsum("ij,ij->i", nn, p) < 0]
            dist, j = tree.query(p, distance_upper_bound=bound)
            ok = np.isfinite(dist)
            if ok.sum() < 20:
                return pose, np.inf
            keep = np.nonzero(ok)[0]
            if trim < 1:
                keep = keep[np.argsort(dist[keep])[: max(20, int(trim * len(keep)))]]
            src, dst, dn = p[keep], tgt[j[keep]], tgt_n[j[keep]]
            w = np.ones(len(src))
            if contact is not None:
                cn, cd = contact
                allp = tf.transform(pose, full)
                h = allp @ cn + cd
                low = allp[h < h.min() + 0.002]
                hl = low @ cn + cd
                src = np.vstack([src, low])
                dst = np.vstack([dst, low - hl[:, None] * cn])
                dn = np.vstack([dn, np.tile(cn, (len(low), 1))])
                w = np.concatenate([w, np.full(len(low), contact_share * len(keep) / len(low))])
            R, t = point_to_plane_step(src, dst, dn, w)
            step = np.eye(4)
            step[:3, :3] = R
            step[:3, 3] = t
            pose = step @ pose
            # re-orthonormalize
            u, _, vt = np.linalg.svd(pose[:3, :3])
            pose[:3, :3] = u @ vt
    p = tf.transform(pose, model.samples)
    dist, _ = tree.query(p, distance_upper_bound=bounds[-1])
    return pose, float(np.median(dist[np.isfinite(dist)])) if np.isfinite(dist).any() else np.inf


def frame_score(frame, intr, model, pose):
    """Cheap projective score of a pose over the whole frame: of the model's camera-facing
    samples that land in the image, the share whose pixel's frame depth agrees within 6 mm,
    minus twice the share where the frame saw more than 1.5 cm behind them (the model would
    be floating in observed free space)."""
    p = tf.transform(pose, model.samples)
    n = model.normals @ pose[:3, :3].T
    p = p[np.einsum("ij,ij->i", n, p) < 0]
    u, v = tf.project(intr, p)
    ok = (u >= 0) & (u < tf.WIDTH - 0.5) & (v >= 0) & (v < tf.HEIGHT - 0.5) & (p[:, 2] > 0)
    if ok.sum() == 0:
        return -9
    ui = np.rint(u[ok]).astype(int)
    vi = np.rint(v[ok]).astype(int)
    fz = frame["z_image"][vi, ui]
    pz = p[ok, 2]
    has = fz > 0
    agree = has & (np.abs(fz - pz) < 0.006)
    behind = has & (fz > pz + 0.015)
    return (agree.sum() - 2 * behind.sum()) / len(pz)


def search(frame, intr, model, seg_pts, seg_n, starts=240, seed=0, max_points=2000, model_samples=1500):
    """Short ICPs from `starts` random rotations on a subsample of the segment (max_points) with
    a sparser set of model samples; returns (score, median residual, pose) sorted best first."""
    c = seg_pts.mean(0)
    rng = np.random.default_rng(seed)
    if len(seg_pts) > max_points:
        pick = rng.choice(len(seg_pts), max_points, replace=False)
        seg_pts, seg_n = seg_pts[pick], seg_n[pick]
    tree = cKDTree(seg_pts)
    light = Model.__new__(Model)
    light.samples, light.normals = model.samples[:model_samples], model.normals[:model_samples]
    light.center, light.radius = model.center, model.radius
    ray = c / np.linalg.norm(c)
    rots = random_rotations(starts, seed)
    results = []
    for R in rots:
        pose = np.eye(4)
        pose[:3, :3] = R
        pose[:3, 3] = c + 0.4 * model.radius * ray - R @ model.center
        pose, med = icp(light, pose, seg_pts, seg_n, tree, bounds=[0.03, 0.015], iters_each=6, trim=0.8)
        if not np.isfinite(med):
            continue
        results.append((frame_score(frame, intr, light, pose), med, pose))
    results.sort(key=lambda r: -r[0])
    return results


def refine(frame, intr, model, pose, seg_pts, seg_n, contact=None):
    tree = cKDTree(seg_pts)
    pose, _ = icp(model, pose, seg_pts, seg_n, tree, bounds=[0.02, 0.01, 0.006, 0.004], iters_each=15, trim=0.9)
    # last rounds only on the unhidden camera-facing samples (self-occlusion by the z-buffer)
    for _ in range(3):
        p, facing, self_ok, unocc = tf.visible_samples(frame, intr, pose, model.verts, model.faces,
                                                       model.samples, model.normals)
        vis = facing & self_ok & unocc
        sub = Model.__new__(Model)
        sub.samples, sub.normals = model.samples[vis], model.normals[vis]
        pose, _ = icp(sub, pose, seg_pts, seg_n, tree, bounds=[0.004], iters_each=15, trim=0.9, facing_only=False,
                      contact=contact, full=model.samples)
    return pose


def silhouette_numbers(frame, intr, model, pose):
    """Of the pixels the posed model covers: the share where the frame has no depth, and, of those
    with depth, the share where the frame saw more than 2 cm beyond the model (the model would
    cover observed free space: its outline spills over the object there, or something else is
    wrong) and more than 2 cm nearer (hidden behind something in front)."""
    z = tf.render_depth(intr, tf.transform(pose, model.verts), model.faces)
    cov = np.isfinite(z)
    fz = frame["z_image"]
    has = cov & (fz > 0)
    return {"covered_pixels": int(cov.sum()),
            "covered_without_depth": round(float((cov & ~(fz > 0)).sum() / max(cov.sum(), 1)), 4),
            "covered_free_space": round(float((has & (fz > z + 0.02)).sum() / max(has.sum(), 1)), 4),
            "covered_hidden": round(float((has & (fz < z - 0.02)).sum() / max(has.sum(), 1)), 4)}


def measure(frame, intr, model, pose, table):
    """The numbers a reference is confirmed by."""
    xyz = frame["xyz"]
    # camera-facing unhidden samples of the posed model and their nearest frame points
    p, facing, self_ok, unocc = tf.visible_samples(frame, intr, pose, model.verts, model.faces,
                                                   model.dense, model.dense_normals)
    vis = facing & self_ok & unocc
    d_vis = tf.nearest_frame_distance(frame, intr, p[vis])
    seen = np.zeros(len(p), bool)
    seen[np.nonzero(vis)[0][d_vis < 0.005]] = True
    # frame points within 1 cm of the model, distance to the model (point-to-plane to the
    # nearest dense sample, which is within about 1 mm of any surface point)
    posed = tf.transform(pose, model.dense)
    posed_n = model.dense_normals @ pose[:3, :3].T
    tree = cKDTree(posed)
    lo, hi = posed.min(0) - 0.01, posed.max(0) + 0.01
    cand = np.nonzero(np.all((xyz > lo) & (xyz < hi), axis=1))[0]
    dist, j = tree.query(xyz[cand], distance_upper_bound=0.01)
    ok = np.isfinite(dist)
    plane = np.abs(np.einsum("ij,ij->i", xyz[cand[ok]] - posed[j[ok]], posed_n[j[ok]]))
    pt_dist = np.minimum(dist[ok], np.maximum(plane, 0))
    n, d = local_table(frame, table, posed)
    heights = posed @ n + d
    return {
        "silhouette": silhouette_numbers(frame, intr, model, pose),
        "frame_points_within_1cm": int(ok.sum()),
        "median_frame_to_model_mm": round(1000 * float(np.median(pt_dist)), 3) if ok.any() else None,
        "camera_facing_unhidden_samples": int(vis.sum()),
        "facing_unhidden_within_5mm": round(float(np.mean(d_vis < 0.005)), 4),
        "median_facing_unhidden_to_frame_mm": round(1000 * float(np.median(d_vis)), 3),
        "facing_self_unhidden_but_occluded": int((facing & self_ok & ~unocc).sum()),
        "visible_fraction": round(float(seen.mean()), 4),
        "table_gap_mm": round(1000 * float(heights.min()), 2),
    }


COLORS = {"cracker_box": (0, 255, 255), "mustard_bottle": (255, 0, 255), "power_drill": (0, 255, 0),
          "tomato_soup_can": (255, 255, 0), "potted_meat_can": (0, 128, 255)}


def overlay(color_png, intr, posed_models, out_png, scale=2):
    """Draw each posed model's z-buffered silhouette outline and inner depth edges (> 1 cm steps)
    on the color image, upscaled by `scale` so thin lines stay visible."""
    im = Image.open(color_png).convert("RGB")
    W, H = im.size
    big = im.resize((W * scale, H * scale), Image.NEAREST)
    arr = np.asarray(big).copy()
    zall = []
    for name, verts_cam, faces in posed_models:
        z = tf._raster(intr[0] * scale * verts_cam[:, 0] / verts_cam[:, 2] + intr[2] * scale + (scale - 1) / 2,
                       intr[1] * scale * verts_cam[:, 1] / verts_cam[:, 2] + intr[3] * scale + (scale - 1) / 2,
                       verts_cam[:, 2], faces, np.full((H * scale, W * scale), np.inf))
        zall.append((name, z))
    for name, z in zall:
        fin = np.isfinite(z)
        zz = np.where(fin, z, 10.0)
        edge = np.zeros_like(fin)
        for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            sh = np.roll(np.roll(zz, dy, 0), dx, 1)
            shf = np.roll(np.roll(fin, dy, 0), dx, 1)
            edge |= fin & (~shf | (sh - zz > 0.01))
        thick = edge | np.roll(edge, 1, 0) | np.roll(edge, 1, 1) | np.roll(np.roll(edge, 1, 0), 1, 1)
        arr[thick] = COLORS.get(name, (255, 255, 255))
    Image.fromarray(arr).save(out_png)


# Templates whose near-symmetric poses the depth cannot tell apart (their 180-degree alternatives
# fit as well) and whose top the shape does not fix: the reference takes the pose with the
# template's +z up, where these YCB meshes have the top of every object whose shape does fix it
# (the mustard bottle's cap, the standing drill). For the soup can the top rim (at +z) is also the
# wider one (radius 31 mm against 28 mm in the last 4 mm), as a can's lid seam is.
UP_BY_CONVENTION = {"cracker_box", "tomato_soup_can"}

# Objects not standing on the table (no contact term): the soup can of frame 2 stands on the
# potted meat can.
RESTS_ON_TABLE = {("000002", "tomato_soup_can"): False}


def pose_change(a, b, model):
    """(mean displacement of the model's vertices in mm, rotation angle in degrees) from a to b."""
    d = np.linalg.norm(tf.transform(a, model.verts) - tf.transform(b, model.verts), axis=1).mean()
    R = a[:3, :3].T @ b[:3, :3]
    ang = np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
    return [round(1000 * float(d), 2), round(float(ang), 2)]


def build_frame(key, overlays_dir, starts, verbose=True, contact=False):
    ply = os.path.join(DATA, "tabletop", "tabletop_%s.ply" % key)
    frame = tf.read_frame(ply)
    intr, resid = tf.fit_intrinsics(frame["xyz"], frame["uv"])
    crop = frame["xyz"][:, 2] < tf.CROP_Z
    table = fit_table(frame["xyz"][crop])
    out = {"intrinsics": intr, "intrinsics_rms_px": resid, "table": table, "objects": []}
    posed = []
    for name, box in OBJECTS[key]:
        t0 = time.time()
        model = Model(name, os.path.join(DATA, "ycb", TEMPLATES[name]))
        idx = segment(frame, table, box)
        seg = frame["xyz"][idx]
        seg_n = estimate_normals(seg)
        res = search(frame, intr, model, seg, seg_n, starts=starts)
        best = res[0]
        pose = refine(frame, intr, model, best[2], seg, seg_n)
        m = measure(frame, intr, model, pose, table)
        alts = alternatives(frame, intr, model, pose, seg, seg_n, table)
        if name in UP_BY_CONVENTION and (pose[:3, :3].T @ table[0])[2] < 0:
            # the depth cannot decide between near-symmetric poses: of those that fit as well,
            # take the one with the template's +z up (see UP_BY_CONVENTION)
            ok = [a for a in alts
                  if (np.asarray(a["pose"]).reshape(4, 4)[:3, :3].T @ table[0])[2] > 0
                  and a["facing_unhidden_within_5mm"] >= m["facing_unhidden_within_5mm"] - 0.02
                  and a["median_facing_unhidden_to_frame_mm"] <= m["median_facing_unhidden_to_frame_mm"] + 0.1]
            if ok:
                pick = max(ok, key=lambda a: a["facing_unhidden_within_5mm"])
                m_old = m
                pose = np.asarray(pick["pose"]).reshape(4, 4)
                m = measure(frame, intr, model, pose, table)
                m["up_by_convention"] = ("the best fit had the template's +z down (seen median %.2f mm, %.3f within "
                                         "5 mm); this pose, %s from it, fits as well and has +z up"
                                         % (m_old["median_facing_unhidden_to_frame_mm"],
                                            m_old["facing_unhidden_within_5mm"], pick["turn"]))
                alts = alternatives(frame, intr, model, pose, seg, seg_n, table)
        if RESTS_ON_TABLE.get((key, name), True):
            # the same refinement with the object's lowest points pulled onto the table: how far
            # the pose moves when the physical contact is enforced is a measure of how well the
            # depth alone fixes it
            plane = local_table(frame, table, tf.transform(pose, model.dense))
            pose_c = refine(frame, intr, model, pose, seg, seg_n, contact=plane)
            mc = measure(frame, intr, model, pose_c, table)
            variant = {k: mc[k] for k in ("median_frame_to_model_mm", "facing_unhidden_within_5mm",
                                          "median_facing_unhidden_to_frame_mm", "table_gap_mm")}
            variant["pose_change_mm_deg"] = pose_change(pose, pose_c, model)
            if contact:
                moved = variant["pose_change_mm_deg"]
                variant = {k: m[k] for k in variant if k in m}
                variant["pose_change_mm_deg"] = moved
                m.update(mc)
                pose = pose_c
                m["without_contact"] = variant
            else:
                m["with_table_contact"] = variant
        m.update({"segment_points": int(len(idx)), "search_score": round(float(best[0]), 4),
                  "runner_up_scores": [round(float(r[0]), 4) for r in res[1:4]],
                  "seconds": round(time.time() - t0, 1)})
        if verbose:
            print(key, name, json.dumps(m), flush=True)
        out["objects"].append({"name": name, "pose": pose, "measure": m, "model": model, "alternatives": alts})
        posed.append((name, tf.transform(pose, model.verts), model.faces))
    if overlays_dir:
        os.makedirs(overlays_dir, exist_ok=True)
        overlay(os.path.join(DATA, "tabletop", "tabletop_%s_color.png" % key), intr, posed,
                os.path.join(overlays_dir, "tabletop_%s_overlay.png" % key))
        zoom_panels(os.path.join(DATA, "tabletop", "tabletop_%s_color.png" % key), frame, intr, posed,
                    [box for _, box in OBJECTS[key]], os.path.join(overlays_dir, "tabletop_%s_zoom.png" % key))
    return out


# What the overlays (written by this tool to --overlays, looked at by eye) showed, per object.
# Filled in by hand after looking; a rerun that moves a pose by more than a few millimetres
# needs a new look.
OVERLAY_NOTES = {
    ("000000", "mustard_bottle"): "yes: the outline follows the bottle's contour and cap within about 2 px; the depth "
                                  "residual inside is mostly within +-5 mm",
    ("000000", "power_drill"): "yes: the outline follows the chuck, grip and battery; on the upper left of the body it lies "
                               "about 2 px outside the drill",
    ("000000", "cracker_box"): "yes: the outline sits on every visible edge of the box within about 1 px",
    ("000000", "tomato_soup_can"): "yes: on the can within 1-2 px, its top edge on the rim (the +z-down best fit before "
                                   "the convention's flip had its top edge 2-3 px below the rim)",
    ("000000", "potted_meat_can"): "roughly: the outline is about 3-4 px (3 mm) right of the can; the can's left fifth lies "
                                   "in the depth image's empty left band (no depth left of u = 45 in these rows), so "
                                   "only its right part holds the fit",
    ("000002", "cracker_box"): "yes: the left, right and bottom edges within about 1 px; the box's top is outside the "
                               "image",
    ("000002", "mustard_bottle"): "yes: the contour within 1-2 px; its lower left is hidden behind the soup can (the "
                                  "residual shows the can nearer)",
    ("000002", "power_drill"): "yes, the weakest: lying on its side, the battery pack and the body's top edge sit on the "
                               "drill's edges and the chuck runs behind the mug's handle (hidden); around the grip the "
                               "frame is up to 1 cm farther than the model",
    ("000002", "tomato_soup_can"): "yes: on the can within 1-2 px, standing on the potted meat can",
    ("000002", "potted_meat_can"): "yes: on the can within 1-2 px; its top is hidden by the soup can standing on it",
}

TRUTH_TEMPLATE_DIR = "../../../../shared/data/ycb"  # from bench/real_scans/truth/ (eval resolves
# a template path relative to the truth file's folder): ../shared/data/ycb from the repo root


def truth_json(key, r, starts):
    fx, fy, cx, cy = r["intrinsics"]
    n, d = r["table"]
    names = [o["name"] for o in r["objects"]]
    doc = {
        "format": "infermod-scene", "version": 1,
        "source": "reference poses of the YCB objects in ../shared/data/tabletop/tabletop_%s.ply (repo-root "
                  "relative), made by bench/real_scans/make_references.py; see docs/real_scans_references.md" % key,
        "cloud": "../shared/data/tabletop/tabletop_%s.ply" % key,
        "crop": {"z_max_m": tf.CROP_Z},
        "units": "m",
        "pose_convention": "4x4 row-major, template file coordinates -> camera frame (x right, y down, z forward, "
                           "the camera at the origin)",
        "intrinsics": {"fx": round(fx, 4), "fy": round(fy, 4), "cx": round(cx, 4), "cy": round(cy, 4),
                       "width": tf.WIDTH, "height": tf.HEIGHT,
                       "fit_rms_px": [float("%.2g" % v) for v in r["intrinsics_rms_px"]]},
        "table_plane": {"normal": [round(float(v), 6) for v in n], "d": round(float(d), 6),
                        "meaning": "n . x + d = 0, n toward the camera (RANSAC then least squares)"},
        "templates": [{"name": nm, "path": TRUTH_TEMPLATE_DIR + "/" + TEMPLATES[nm]} for nm in names],
        "ground": None,
        "objects": [],
    }
    for o in r["objects"]:
        m = dict(o["measure"])
        doc["objects"].append({
            "template": o["name"],
            "pose": [round(float(v), 7) for v in o["pose"].ravel()],
            "symmetry": SYMMETRY[o["name"]],
            "visible_fraction": m.pop("visible_fraction"),
            "icp_residual_mm": m["median_frame_to_model_mm"],
            "method": "segment: frame points in the image box %s (pixels), more than 4 mm above the table, largest "
                      "connected piece (%d points); search: %d seeded random rotations, each a short trimmed "
                      "point-to-plane ICP of the template's camera-facing samples onto the segment, scored on the whole "
                      "frame; refine: trimmed point-to-plane ICP with bounds 20-4 mm, the last rounds on the z-buffered "
                      "unhidden camera-facing samples only" % (list(dict(OBJECTS[key])[o["name"]]),
                                                               m["segment_points"], starts),
            "overlay_checked": OVERLAY_NOTES.get((key, o["name"]), "not yet looked at"),
            "measures": m,
            "alternatives": o["alternatives"],
        })
    return doc


def principal_axes(model):
    """The template's principal axes (of its dense surface samples) and its bounding-box center."""
    q = model.dense - model.dense.mean(0)
    _, vec = np.linalg.eigh(q.T @ q)
    return vec.T, model.center


def alternatives(frame, intr, model, pose, seg, seg_n, table):
    """The pose turned by 180 degrees about each of the template's principal axes (through its
    center), refined the same way and measured: which near-symmetric poses the depth cannot tell
    from the reference."""
    axes, c = principal_axes(model)
    out = []
    for i, a in enumerate(axes):
        S = np.eye(4)
        S[:3, :3] = rotation_about(a, np.pi)
        S[:3, 3] = c - S[:3, :3] @ c
        alt = refine(frame, intr, model, pose @ S, seg, seg_n)
        m = measure(frame, intr, model, alt, table)
        out.append({
            "turn": "180 degrees about the template's principal axis %d (%s, template coordinates, through %s)"
                    % (i, [round(float(v), 4) for v in a], [round(float(v), 4) for v in c]),
            "median_facing_unhidden_to_frame_mm": m["median_facing_unhidden_to_frame_mm"],
            "facing_unhidden_within_5mm": m["facing_unhidden_within_5mm"],
            "median_frame_to_model_mm": m["median_frame_to_model_mm"],
            "pose_change_mm_deg": pose_change(pose, alt, model),
            "pose": [round(float(v), 7) for v in alt.ravel()],
        })
    return out


def annotate(truth_dir, frames):
    """Add the overlay notes and the 180-degree alternatives to existing truth files (no new search)."""
    for key in frames:
        path = os.path.join(truth_dir, "tabletop_%s.json" % key)
        doc = json.load(open(path))
        frame = tf.read_frame(os.path.join(DATA, "tabletop", "tabletop_%s.ply" % key))
        intr = tuple(doc["intrinsics"][k] for k in ("fx", "fy", "cx", "cy"))
        table = (np.asarray(doc["table_plane"]["normal"]), doc["table_plane"]["d"])
        boxes = dict(OBJECTS[key])
        for o in doc["objects"]:
            name = o["template"]
            o["overlay_checked"] = OVERLAY_NOTES.get((key, name), "not yet looked at")
            o["symmetry"] = SYMMETRY[name]
            model = Model(name, os.path.join(DATA, "ycb", TEMPLATES[name]))
            o["measures"]["silhouette"] = silhouette_numbers(frame, intr, model, np.asarray(o["pose"]).reshape(4, 4))
            print(key, name, o["measures"]["silhouette"], flush=True)
            if "alternatives" in o:
                continue
            idx = segment(frame, table, boxes[name])
            seg = frame["xyz"][idx]
            o["alternatives"] = alternatives(frame, intr, model, np.asarray(o["pose"]).reshape(4, 4), seg,
                                             estimate_normals(seg), table)
            print(key, name, [(a["median_facing_unhidden_to_frame_mm"], a["facing_unhidden_within_5mm"],
                               a["pose_change_mm_deg"]) for a in o["alternatives"]], flush=True)
        with open(path, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", nargs="+", default=["000000", "000002"])
    ap.add_argument("--overlays", default="/work/notes/tabletop_overlays")
    ap.add_argument("--starts", type=int, default=240)
    ap.add_argument("--dump", default=None, help="write the raw poses and numbers to this JSON")
    ap.add_argument("--truth", default=os.path.join(HERE, "truth"), help="folder for tabletop_<frame>.json")
    ap.add_argument("--contact", action="store_true", help="also pull each object's lowest points onto the table "
                                                            "(not used for the published references)")
    ap.add_argument("--annotate", action="store_true", help="only add the overlay notes and the 180-degree "
                                                             "alternatives to the existing truth files")
    args = ap.parse_args()
    if args.annotate:
        annotate(args.truth, args.frames)
        return
    dump = {}
    for key in args.frames:
        r = build_frame(key, args.overlays, args.starts, contact=args.contact)
        if args.truth:
            os.makedirs(args.truth, exist_ok=True)
            with open(os.path.join(args.truth, "tabletop_%s.json" % key), "w") as f:
                json.dump(truth_json(key, r, args.starts), f, indent=1)
                f.write("\n")
        dump[key] = {"intrinsics": r["intrinsics"], "table": [list(r["table"][0]), r["table"][1]],
                     "objects": [{"name": o["name"], "pose": o["pose"].tolist(), "measure": o["measure"]}
                                 for o in r["objects"]]}
    if args.dump:
        with open(args.dump, "w") as f:
            json.dump(dump, f, indent=1)



def zoom_panels(color_png, frame, intr, posed_models, boxes, out_png, scale=3, margin=12):
    """Per object a row of four zoomed crops of its image box: the color image with the
    model's outline, the same with the frame's depth edges in black, the color image alone, and
    the depth residual frame z - model z (blue: the
    frame is nearer than the model, red: farther; full color at 1 cm; gray where the model does
    not cover the pixel or the frame has no depth)."""
    im = np.asarray(Image.open(color_png).convert("RGB"))
    rows = []
    for (name, verts_cam, faces), box in zip(posed_models, boxes):
        u0, v0, u1, v1 = box
        u0, v0 = max(0, u0 - margin), max(0, v0 - margin)
        u1, v1 = min(tf.WIDTH - 1, u1 + margin), min(tf.HEIGHT - 1, v1 + margin)
        z = tf.render_depth(intr, verts_cam, faces)
        crop = im[v0:v1 + 1, u0:u1 + 1]
        zc = z[v0:v1 + 1, u0:u1 + 1]
        fz = frame["z_image"][v0:v1 + 1, u0:u1 + 1]
        fin = np.isfinite(zc)
        edge = np.zeros_like(fin)
        zz = np.where(fin, zc, 10.0)
        for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            edge |= fin & (~np.roll(np.roll(fin, dy, 0), dx, 1) | (np.roll(np.roll(zz, dy, 0), dx, 1) - zz > 0.01))
        a = crop.copy()
        a[edge] = COLORS.get(name, (255, 255, 255))
        res = np.full(crop.shape, 40, np.uint8)
        ok = fin & (fz > 0)
        r = np.clip((fz - zz) / 0.01, -1, 1)[ok]
        # white at 0, red where the frame is farther than the model, blue where nearer
        res[ok, 0] = (255 * (1 - np.clip(-r, 0, 1))).astype(np.uint8)
        res[ok, 1] = (255 * (1 - np.abs(r))).astype(np.uint8)
        res[ok, 2] = (255 * (1 - np.clip(r, 0, 1))).astype(np.uint8)
        # the frame's own depth edges (steps over 1 cm, or depth next to no depth) in black on the
        # color image, and the model outline: shows how the depth image sits on the color image
        fzz = np.where(fz > 0, fz, 10.0)
        dedge = np.zeros_like(fin)
        for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            dedge |= (fz > 0) & (np.roll(np.roll(fzz, dy, 0), dx, 1) - fzz > 0.01)
        b = crop.copy()
        b[dedge] = (0, 0, 0)
        b[edge] = COLORS.get(name, (255, 255, 255))
        row = np.concatenate([a, b, crop, res], axis=1)
        rows.append(np.kron(row, np.ones((scale, scale, 1), np.uint8)))
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 6), (0, width - r.shape[1]), (0, 0))) for r in rows]
    Image.fromarray(np.concatenate(rows, axis=0)).save(out_png)


if __name__ == "__main__":
    main()
