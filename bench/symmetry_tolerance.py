"""What detect_symmetries finds on the real meshes in ../shared/data, and how far each tried
rotation moved the surface: the measurement behind SymmetryOptions' tolerances (docs/symmetry.md).

    .venv/bin/python bench/symmetry_tolerance.py            # markdown table on stdout

For every mesh: what was found, the passing rotation that moved the surface most (the margin
below the tolerances) and the failing rotation that moved it least (the margin above them), as
fractions of the extent (twice the largest vertex distance from the center); turns by 5 degrees,
which only the continuous test tries and which pass on any mesh, are left out.
"""
from __future__ import annotations

import os
import sys
import time

from common import REPO

sys.path.insert(0, os.path.join(REPO, "build", "addon_stage"))
from infermod import core  # noqa: E402

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
MESHES = ["ycb/YcbTomatoSoupCan.obj", "ycb/YcbMasterChefCan.obj", "ycb/YcbPottedMeatCan.obj", "ycb/YcbCrackerBox.obj",
          "ycb/YcbGelatinBox.obj", "ycb/YcbMustardBottle.obj", "ycb/YcbPowerDrill.obj", "ycb/YcbBanana.obj",
          "bunny/bunny_lowres.obj", "pcl/cube.ply"]


def summary(s):
    if s["spherical"]:
        return "spherical"
    if s["continuous"]:
        return "continuous" + (" + flip" if len(s["rotations"]) > 1 else "")
    return "none" if len(s["rotations"]) <= 1 else "%d rotations" % len(s["rotations"])


def main():
    if not os.path.isdir(SHARED):
        sys.exit("../shared/data is absent: nothing to measure")
    rows = ["| mesh | found | seconds | rotations tried | worst passing: mean / p90 | best failing: mean / p90 (angle) |",
            "|---|---|---|---|---|---|"]
    for rel in MESHES:
        path = os.path.join(SHARED, rel)
        if not os.path.exists(path):
            continue
        v, f = core.read_mesh(path)[:2]
        t = time.perf_counter()
        s = core.detect_symmetries(v, f)
        secs = time.perf_counter() - t
        # Turns by 5 degrees (only part of the continuous test) move any surface little: left out.
        tests = [x for x in s["tests"] if abs(x["angle_deg"] - 5.0) > 1e-6]
        passed = [x for x in tests if x["passed"]]
        failed = [x for x in tests if not x["passed"]]
        wp = max(passed, key=lambda x: x["mean"]) if passed else None
        bf = min(failed, key=lambda x: x["mean"]) if failed else None
        rows.append("| %s | %s | %.2f | %d | %s | %s |" % (
            os.path.basename(rel), summary(s), secs, len(tests),
            "%.4f / %.4f" % (wp["mean"], wp["tail"]) if wp else "-",
            "%.4f / %.4f (%.0f deg)" % (bf["mean"], bf["tail"], bf["angle_deg"]) if bf else "-"))
        print(rows[-1], file=sys.stderr, flush=True)
    print("\n".join(rows))


if __name__ == "__main__":
    main()
