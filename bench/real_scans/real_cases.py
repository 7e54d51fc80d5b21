"""The pure pieces of the real-scan suite (bench/real_scans/run.py): the case list, reference
poses in the form `infermod eval` reads, the depth crop, and the ADD pose error. numpy only, so
tests/python/test_real_truth.py checks them without running any method.

Every pose here is a 4x4 row-major similarity, template file coordinates -> scene
(docs/formats.md): a template in millimeters carries its 0.001 inside the pose.
"""
from __future__ import annotations

import json
import os
import re

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
CASES = os.path.join(HERE, "cases.json")


def repo_path(p: str) -> str:
    """A case-list path (relative to the repository root, e.g. ../shared/data/...) made absolute."""
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(REPO, p))


def load_cases(path: str = CASES) -> list:
    """The case list: a JSON list of cases; raises ValueError naming the case and key at fault."""
    cases = json.load(open(path))
    if not isinstance(cases, list) or not cases:
        raise ValueError("%s: expected a non-empty list of cases" % path)
    names = set()
    for i, c in enumerate(cases):
        for key in ("name", "scene", "templates", "truth"):
            if key not in c:
                raise ValueError("%s: cases[%d] has no %r" % (path, i, key))
        if c["name"] in names:
            raise ValueError("%s: case name %r appears twice" % (path, c["name"]))
        names.add(c["name"])
        for j, t in enumerate(c["templates"]):
            if t.get("kind") not in ("mesh", "points"):
                raise ValueError("%s: cases[%d].templates[%d].kind must be \"mesh\" or \"points\"" % (path, i, j))
            if not float(t.get("scale", 1.0)) > 0:
                raise ValueError("%s: cases[%d].templates[%d].scale must be > 0" % (path, i, j))
    return cases


def pose_matrix(values, what: str = "pose") -> np.ndarray:
    """16 numbers (row-major) as a 4x4 matrix, checked to be a similarity as eval checks it."""
    a = np.asarray(values, dtype=np.float64)
    if a.size != 16 or not np.all(np.isfinite(a)):
        raise ValueError("%s: expected 16 finite numbers (row-major 4x4), got %d" % (what, a.size))
    m = a.reshape(4, 4)
    if not np.allclose(m[3], [0, 0, 0, 1]):
        raise ValueError("%s: the bottom row is not 0 0 0 1" % what)
    det = np.linalg.det(m[:3, :3])
    if det <= 0:
        raise ValueError("%s: the rotation part has a non-positive determinant" % what)
    s = det ** (1.0 / 3.0)
    r = m[:3, :3] / s
    if np.abs(r.T @ r - np.eye(3)).max() > 1e-4:
        raise ValueError("%s: not a similarity (R^T R differs from I by more than 1e-4 after dividing by the scale)" % what)
    return m


def pose_scale(m: np.ndarray) -> float:
    return float(np.linalg.det(m[:3, :3]) ** (1.0 / 3.0))


def uwa_truth(truth_path: str) -> list:
    """The UWA reference (../shared/data/uwa/truth.json) as [(template name, template file,
    4x4 pose)]. Its poses already map template file coordinates to the scene, the mm -> m factor
    inside the parasaurolophus pose, which is what eval takes; the declared template_scale is
    checked against the pose so a change of convention in the file fails loudly."""
    t = json.load(open(truth_path))
    folder = os.path.dirname(os.path.abspath(truth_path))
    out = []
    for i, o in enumerate(t["objects"]):
        what = "%s: objects[%d].pose" % (truth_path, i)
        m = pose_matrix(o["pose"], what)
        declared = float(o.get("template_scale", 1.0))
        if abs(pose_scale(m) / declared - 1) > 1e-3:
            raise ValueError("%s: the scale in the pose (%g) is not template_scale (%g)" % (what, pose_scale(m), declared))
        name = o["template"]
        out.append((name, os.path.join(folder, t["templates"][name]), m))
    return out


def scene_truth(truth_path: str, case_templates: dict) -> list:
    """A reference in the project's SCENE.json form (docs/formats.md; the tabletop and milk
    files under bench/real_scans/truth/) as [(template name, template file, 4x4 pose)].
    Template names are the case's; a file may also name objects by "name" instead of
    "template", and may leave its templates out when they are the case's."""
    t = json.load(open(truth_path))
    folder = os.path.dirname(os.path.abspath(truth_path))
    files = {x["name"]: os.path.normpath(os.path.join(folder, x["path"])) for x in t.get("templates", [])}
    out = []
    for i, o in enumerate(t["objects"]):
        name = o.get("template", o.get("name"))
        if name not in case_templates:
            raise ValueError("%s: objects[%d] names template %r, which the case does not have (%s)"
                             % (truth_path, i, name, ", ".join(sorted(case_templates))))
        out.append((name, files.get(name, case_templates[name]), pose_matrix(o["pose"], "%s: objects[%d].pose" % (truth_path, i))))
    return out


def read_truth(case: dict):
    """(objects, why): the case's reference as [(template, file, pose)], or None and the reason
    ("no reference yet: FILE is absent")."""
    spec = case["truth"]
    kind, path = (("uwa", spec["uwa"]) if isinstance(spec, dict) else ("scene", spec))
    path = repo_path(path)
    if not os.path.exists(path):
        return None, "no reference yet: %s is absent" % os.path.relpath(path, REPO)
    templates = {t["name"]: repo_path(t["path"]) for t in case["templates"]}
    return (uwa_truth(path) if kind == "uwa" else scene_truth(path, templates)), ""


def truth_camera(case: dict):
    """"FX,FY,CX,CY,WIDTH" for `infermod eval --camera` when the case's reference records the
    frame's pinhole intrinsics (the tabletop frames' do), else None (a laser scan has none)."""
    spec = case["truth"]
    if isinstance(spec, dict) or not os.path.exists(repo_path(spec)):
        return None
    intr = json.load(open(repo_path(spec))).get("intrinsics")
    if not intr:
        return None
    return ",".join("%g" % intr[k] for k in ("fx", "fy", "cx", "cy", "width"))


def eval_scene(objects, geometry: dict) -> dict:
    """The SCENE.json eval reads: objects [(template, file, pose)], geometry: template name ->
    the mesh eval scores it with (the template itself, or a mesh made from a point template).
    No ground: a real scene's support is not at z = 0."""
    return {"format": "infermod-scene", "version": 1, "source": "bench/real_scans/run.py",
            "templates": [{"name": n, "path": p} for n, p in geometry.items()],
            "objects": [{"template": n, "pose": m.reshape(-1).tolist()} for n, _, m in objects],
            "ground": None}


def add_error(points: np.ndarray, truth_pose: np.ndarray, found_pose: np.ndarray) -> float:
    """ADD: the mean distance between the template's points placed by the found pose and by the
    reference pose (Hinterstoisser et al. 2012), in scene units; not symmetry-aware."""
    p = np.asarray(points, dtype=np.float64)
    a = p @ truth_pose[:3, :3].T + truth_pose[:3, 3]
    b = p @ found_pose[:3, :3].T + found_pose[:3, 3]
    return float(np.linalg.norm(a - b, axis=1).mean())


def with_scale(pose: np.ndarray, s: float) -> np.ndarray:
    """A pose of the template scaled by s turned into a pose of the template file: pose * diag(s, s, s, 1)."""
    return pose @ np.diag([s, s, s, 1.0])


_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2", "int16": "<i2",
              "ushort": "<u2", "uint16": "<u2", "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4",
              "float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8"}


def _ply_header(data: bytes, src: str):
    end = data.find(b"end_header\n")
    if end < 0:
        raise ValueError("%s: no end_header" % src)
    end += len(b"end_header\n")
    header = data[:end].decode("ascii")
    fmt = re.search(r"^format (\w+)", header, re.M).group(1)
    m = re.search(r"^element vertex (\d+)\n((?:property .*\n)+)", header, re.M)
    if not m:
        raise ValueError("%s: no vertex element" % src)
    props = re.findall(r"^property (\w+) (\w+)$", m.group(2), re.M)
    if len(props) != m.group(2).count("property "):
        raise ValueError("%s: list properties in the vertex element are not supported" % src)
    first = header.index("element ") == header.index("element vertex")
    return header, end, fmt, int(m.group(1)), props, first


def read_ply_vertices(src: str, fields: str = "x y z") -> np.ndarray:
    """Vertex properties of a PLY (ascii or binary little-endian, vertex element first) as an
    (N, len(fields)) float64 array, e.g. fields "nx ny nz": enough for the tests' checks,
    without the built module."""
    data = open(src, "rb").read()
    header, end, fmt, count, props, first = _ply_header(data, src)
    if not first:
        raise ValueError("%s: the vertex element must come first" % src)
    names = [n for _, n in props]
    if fmt == "ascii":
        # Vertex lines hold exactly one value per scalar property, so the first values in order are theirs.
        a = np.array(data[end:].split(maxsplit=count * len(names))[:count * len(names)], dtype=np.float64)
        a = a.reshape(count, len(names))
    elif fmt == "binary_little_endian":
        a = np.frombuffer(data, dtype=np.dtype([(n, _PLY_TYPES[t]) for t, n in props]), count=count, offset=end)
        a = np.stack([a[n] for n in names], axis=1).astype(np.float64)
    else:
        raise ValueError("%s: format %s is not read here" % (src, fmt))
    missing = [c for c in fields.split() if c not in names]
    if missing:
        raise ValueError("%s: the vertices have no %s" % (src, ", ".join(missing)))
    return a[:, [names.index(c) for c in fields.split()]]


def crop_ply_z(src: str, dst: str, z_max: float) -> tuple:
    """Copies a binary little-endian vertex-only PLY keeping the points with z < z_max, with the
    header (comments included) unchanged but for the count: the crop gives a method nothing
    the original file did not. Returns (points kept, points read)."""
    data = open(src, "rb").read()
    header, end, fmt, count, props, _ = _ply_header(data, src)
    if fmt != "binary_little_endian" or len(re.findall(r"^element ", header, re.M)) != 1:
        raise ValueError("%s: only a binary little-endian PLY of vertices alone is cropped" % src)
    v = np.frombuffer(data, dtype=np.dtype([(n, _PLY_TYPES[t]) for t, n in props]), count=count, offset=end)
    keep = v[np.isfinite(v["z"]) & (v["z"] < z_max)]
    new_header = re.sub(r"^element vertex \d+", "element vertex %d" % len(keep), header, count=1, flags=re.M)
    with open(dst, "wb") as f:
        f.write(new_header.encode("ascii"))
        f.write(keep.tobytes())
    return len(keep), count
