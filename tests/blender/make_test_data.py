"""Writes tests/data/small_cloud_normals_colors.ply (run once; the output is committed).

300 points on a sphere of radius 0.5 centered at (2, -1, 0.5), with outward unit normals and
uchar colors. The center is off the origin on purpose: Blender gives loose vertices
normalize(position) as their normal, so a check that the file's normals survived must use
normals that are NOT proportional to the positions (see shared/reference/blender_notes.md).
Plain Python (numpy only), so it also runs outside Blender.
"""
from pathlib import Path

import numpy as np

CENTER = np.array([2.0, -1.0, 0.5])
RADIUS = 0.5
N = 300


def sphere_points(n, seed):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return CENTER + RADIUS * d, d


def main():
    p, nrm = sphere_points(N, seed=7)
    col = np.clip(np.round((nrm * 0.5 + 0.5) * 255), 0, 255).astype(int)
    out = Path(__file__).resolve().parents[1] / "data" / "small_cloud_normals_colors.ply"
    lines = ["ply", "format ascii 1.0", "comment infermod test data: sphere r=0.5 at (2,-1,0.5), "
             "outward normals, color = 255*(normal/2+1/2); see tests/blender/make_test_data.py",
             "element vertex %d" % N]
    lines += ["property float %s" % a for a in ("x", "y", "z", "nx", "ny", "nz")]
    lines += ["property uchar %s" % a for a in ("red", "green", "blue")]
    lines.append("end_header")
    for q, m, c in zip(p, nrm, col):
        lines.append("%.6f %.6f %.6f %.6f %.6f %.6f %d %d %d" % (*q, *m, *c))
    out.write_text("\n".join(lines) + "\n")
    print("wrote", out, out.stat().st_size, "bytes")


if __name__ == "__main__":
    main()
