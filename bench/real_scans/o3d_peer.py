"""The Open3D 0.19 peer of the real-scan suite as its own process (so run.py times every method
the same way: wall and CPU time of the processes): the harness's FPFH + RANSAC + point-to-plane
ICP (bench/run_benchmarks.py, peer_recognition), repeated per template with removal of the
points each find explains, on a real scan.

    .venv/bin/python bench/real_scans/o3d_peer.py --scene S --model NAME=POINTS.pcd[:SCALE] ... \
        --voxel 0.005 --out RESULT.json

Each model is a point file in meters (run.py samples mesh templates into one); SCALE is the
factor from the template file's units to the scene's, and the poses written are of the template
file (pose * diag(SCALE)), as `infermod eval` reads them. The dominant plane is removed
whatever its tilt (a table seen by a camera), as an Open3D user would.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from run_benchmarks import peer_recognition, write_result  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--model", action="append", required=True, help="NAME=POINTS.pcd[:SCALE]")
    ap.add_argument("--voxel", type=float, required=True, help="FPFH voxel (m)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    import open3d as o3d
    clouds, scales = {}, {}
    for spec in args.model:
        name, rest = spec.split("=", 1)
        path, _, scale = rest.partition(":")
        pc = o3d.io.read_point_cloud(path, remove_nan_points=True, remove_infinite_points=True)
        if len(pc.points) == 0:
            sys.exit("o3d_peer: %s has no points" % path)
        clouds[name], scales[name] = pc, float(scale or 1.0)
    # The scene's diagonal would make the plane tolerance centimeters on a camera frame with the
    # room behind it; 0.4% of 1 m (4 mm) is what the harness uses on its meter-sized heaps.
    found, secs = peer_recognition(o3d, args.scene, {}, args.voxel, model_clouds=clouds, ground_any_direction=True,
                                   ground_scale=1.0)
    for f in found:
        # run.py scaled the model points by SCALE already; the pose must be of the file's template.
        s = scales[f["template"]]
        f["pose"] = (np.asarray(f["pose"]).reshape(4, 4) @ np.diag([s, s, s, 1.0])).reshape(-1).tolist()
    write_result(args.out, "Open3D 0.19 FPFH+RANSAC+ICP", found, secs)
    print(json.dumps({"found": len(found), "seconds": secs}))


if __name__ == "__main__":
    main()
