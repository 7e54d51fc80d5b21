"""Writes the templates of the README's Reconstruct example as OBJ files: a box, the same box
with a notch cut from one top edge (the similar-but-different pair of the dissertation's
Example 2) and a can. Usage: python3 make_example_templates.py OUT_DIR"""
import math
import os
import sys


def extrusion(profile, depth):
    """Closed, outward-wound mesh of a counter-clockwise (x, z) profile swept along y; the end caps
    are fans from the profile's first vertex (which must see every other vertex)."""
    n = len(profile)
    vertices = [(x, y, z) for y in (-depth / 2, depth / 2) for x, z in profile]
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, n + j, j), (i, n + i, n + j)]
    faces += [(0, i, i + 1) for i in range(1, n - 1)] + [(n, n + i + 1, n + i) for i in range(1, n - 1)]
    return vertices, faces


def can(radius, height, segments=48):
    ring = [(radius * math.cos(2 * math.pi * k / segments), radius * math.sin(2 * math.pi * k / segments)) for k in range(segments)]
    vertices = [(x, y, 0.0) for x, y in ring] + [(x, y, height) for x, y in ring] + [(0, 0, 0), (0, 0, height)]
    faces = []
    for i in range(segments):
        j = (i + 1) % segments
        faces += [(i, j, segments + j), (i, segments + j, segments + i), (2 * segments, j, i),
                  (2 * segments + 1, segments + i, segments + j)]
    return vertices, faces


def save(path, mesh):
    vertices, faces = mesh
    with open(path, "w") as f:
        f.writelines("v %.6f %.6f %.6f\n" % v for v in vertices)
        f.writelines("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in faces)


def main(out):
    os.makedirs(out, exist_ok=True)
    save(os.path.join(out, "box.obj"), extrusion([(-0.1, 0), (0.1, 0), (0.1, 0.08), (-0.1, 0.08)], 0.12))
    save(os.path.join(out, "notched_box.obj"),
         extrusion([(0.04, 0.04), (0.04, 0.08), (-0.1, 0.08), (-0.1, 0), (0.1, 0), (0.1, 0.04)], 0.12))
    save(os.path.join(out, "can.obj"), can(0.05, 0.15))


if __name__ == "__main__":
    main(sys.argv[1])
