"""How closely a tabletop frame's points lie on a template at its reference pose: of the points
(above the table) within one delta-sized shell of the posed template, the share within each fit
distance. A development probe behind verify.fit_ground_sigmas (docs/reconstruct.md).

    .venv/bin/python bench/real_scans/fit_at_reference.py tabletop_000000 1   # case, object index

Needs the suite's crop (bench/out/real_scans/<case>/scene_z1.5.ply, written by run.py) and scipy
(requirements-bench.txt)."""
import json
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "build", "addon_stage"))
from infermod import core  # noqa: E402

SHELL = 0.014         # the drill's delta; the purity shell is one delta
ABOVE_TABLE = 0.006   # points closer to the table plane are the removed floor
DISTANCES = (0.002, 0.003, 0.004, 0.0055, 0.007, 0.01)


def main(case, index):
    truth_dir = os.path.join(REPO, "bench", "real_scans", "truth")
    truth = json.load(open(os.path.join(truth_dir, case + ".json")))
    obj = truth["objects"][index]
    pose = np.array(obj["pose"]).reshape(4, 4)
    path = next(t["path"] for t in truth["templates"] if t["name"] == obj["template"])
    vertices, faces, _ = core.read_mesh(os.path.normpath(os.path.join(truth_dir, path)))
    surface = np.asarray(core.sample_surface(vertices, faces, 40000, iterations=0)[0], float) @ pose[:3, :3].T + pose[:3, 3]
    points = np.asarray(core.read_point_cloud(os.path.join(REPO, "bench", "out", "real_scans", case, "scene_z1.5.ply")).positions, float)
    plane = truth["table_plane"]
    points = points[points @ np.array(plane["normal"]) + plane["d"] > ABOVE_TABLE]
    lo, hi = surface.min(0), surface.max(0)
    in_box = points[np.all((points >= lo) & (points <= hi), axis=1)]
    d = cKDTree(surface).query(in_box)[0]
    d = d[d < SHELL]
    print("%s %s: %d points in its box, %d within %.0f mm of it" % (case, obj["template"], len(in_box), len(d), SHELL * 1000))
    for f in DISTANCES:
        print("  within %.1f mm: %.3f" % (f * 1000, (d < f).mean()))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
