"""`infermod tile` and `infermod merge` end to end (docs/tiling.md): a harness scene cut into 8
tiles, each tile reconstructed as its own job, the results merged. The merged result must hold
the objects the untiled run found, at the same poses."""
import json
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("INFERMOD_CLI", os.path.join(REPO, "build", "native", "infermod"))

if not os.path.exists(CLI):
    pytest.skip("the infermod CLI is missing at %s: run `python3 build_addon.py` first" % CLI, allow_module_level=True)

BOXES = {"crate": (0.30, 0.20, 0.12), "brick": (0.20, 0.10, 0.06)}
# Poses only: the solids cost most of a run and the merge copies them as files.
FAST = ["--no-solids"]


def run(*args):
    r = subprocess.run([CLI] + [str(a) for a in args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


def write_box(path, size):
    sx, sy, sz = size
    v = [((x - 0.5) * sx, (y - 0.5) * sy, (z - 0.5) * sz) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    f = [(1, 3, 2), (2, 3, 4), (5, 6, 7), (6, 8, 7), (1, 2, 5), (2, 6, 5), (3, 7, 4), (4, 7, 8), (1, 5, 3), (3, 5, 7),
         (2, 4, 6), (4, 8, 6)]
    with open(path, "w") as fh:
        fh.writelines("v %.9g %.9g %.9g\n" % p for p in v)
        fh.writelines("f %d %d %d\n" % t for t in f)
    return np.array(v)


def corners(obj, boxes):
    """The posed box's corners: compared as a set, the boxes' symmetric poses are one pose."""
    m = np.array(obj["pose"]).reshape(4, 4)
    return boxes[obj["template"]] @ m[:3, :3].T + m[:3, 3]


def pose_distance(a, b, boxes):
    """The largest distance from a corner of one posed box to the nearest corner of the other."""
    ca, cb = corners(a, boxes), corners(b, boxes)
    d = np.linalg.norm(ca[:, None, :] - cb[None, :, :], axis=2)
    return max(d.min(axis=1).max(), d.min(axis=0).max())


def test_eight_tiles_merged_give_the_untiled_objects(tmp_path):
    boxes = {n: write_box(tmp_path / (n + ".obj"), s) for n, s in BOXES.items()}
    templates = sum([["--template", "%s=%s" % (n, tmp_path / (n + ".obj"))] for n in BOXES], [])
    scene, cloud = tmp_path / "SCENE.json", tmp_path / "cloud.ply"
    # Spread out on a wide floor, as a site is, so that a tile's core is not the whole scene.
    run("pile", *templates, "--count", 6, "--spread", 7, "--seed", 5, "--out", scene)
    run("scan", scene, "--out", cloud, "--views", 4, "--resolution", 110, "--seed", 1)
    whole = tmp_path / "whole"
    run("reconstruct", cloud, *templates, "--out", whole, *FAST)

    tiles = tmp_path / "tiles"
    out = run("tile", cloud, *templates, "--tiles", 8, "--out", tiles)
    manifest = json.loads((tiles / "TILES.json").read_text())
    assert len(manifest["tiles"]) == 8
    assert abs(manifest["overlap"] - 1.5 * np.linalg.norm(BOXES["crate"])) < 1e-6
    assert sum(t["core_points"] for t in manifest["tiles"]) == manifest["points"]
    assert "8 tiles" in out

    clouds = [tiles / t["cloud"] for t in manifest["tiles"]]
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda c: run("reconstruct", c, *templates, "--out", str(c) + ".out", *FAST), clouds))
    merged = tmp_path / "merged"
    out = run("merge", tiles / "TILES.json", *[str(c) + ".out/RESULT.json" for c in clouds], "--out", merged)

    a = json.loads((whole / "RESULT.json").read_text())["objects"]
    m = json.loads((merged / "RESULT.json").read_text())
    b = m["objects"]
    assert m["tiles"] == 8 and m["outside_core"] > 0, out  # the overlaps saw objects twice
    assert len(b) == len(a), out
    used = set()
    worst = 0.0
    for o in a:
        same = [(pose_distance(o, p, boxes), j) for j, p in enumerate(b) if p["template"] == o["template"] and j not in used]
        assert same, "no merged %s for the untiled one at %s" % (o["template"], o["pose"][3::4])
        d, j = min(same)
        used.add(j)
        worst = max(worst, d)
    assert worst < 1e-4, "a merged pose differs from the untiled one by %.3g" % worst

    # And as a result of its own: scored against the whole scene, as the untiled one is.
    f1 = []
    for r in (whole, merged):
        run("eval", "--truth", scene, "--result", r / "RESULT.json", "--json", r / "eval.json")
        f1.append(json.loads((r / "eval.json").read_text())["f1"])
    assert f1[1] == f1[0]


def test_merge_names_a_tile_without_a_result(tmp_path):
    write_box(tmp_path / "crate.obj", BOXES["crate"])
    pts = np.random.default_rng(1).uniform(0, 4, size=(3000, 3)).astype(np.float32)
    cloud = tmp_path / "c.xyz"
    np.savetxt(cloud, pts)
    run("tile", cloud, "--overlap", 0.5, "--tiles", 4, "--out", tmp_path / "t")
    empty = tmp_path / "r.json"
    empty.write_text(json.dumps({"format": "infermod-result", "version": 1, "cloud": str(tmp_path / "t" / "tile_000.ply"),
                                 "objects": []}))
    r = subprocess.run([CLI, "merge", tmp_path / "t" / "TILES.json", empty, "--out", tmp_path / "m"], capture_output=True, text=True)
    assert r.returncode == 1
    assert "tile_001.ply has no result" in r.stderr
    r = subprocess.run([CLI, "tile", cloud, "--out", tmp_path / "u"], capture_output=True, text=True)
    assert r.returncode == 1 and "--overlap" in r.stderr


def test_python_tiles_and_merges_as_the_cli_does(tmp_path):
    from infermod import core
    pts = np.random.default_rng(2).uniform(0, 4, size=(5000, 3)).astype(np.float32)
    t = core.tile_cloud(pts, overlap=0.5, tiles=4)
    assert len(t["tiles"]) == 4 and sum(x["core_points"] for x in t["tiles"]) == len(pts)
    for x in t["tiles"]:
        lo, hi = np.array(x["core"][0]) - 0.5, np.array(x["core"][1]) + 0.5
        inside = np.flatnonzero(np.all((pts >= lo.astype(np.float32)) & (pts <= hi.astype(np.float32)), axis=1))
        assert np.array_equal(x["points"], inside)
    # One object found by two tiles: only the tile owning its center keeps it.
    cores = [x["core"] for x in t["tiles"]]
    pose = np.eye(4)
    pose[:3, 3] = np.array(cores[0][0]) + 0.1  # just inside tile 0's core
    m = core.merge_results(t["box"], cores, [[("crate", pose, 0.5)], [("crate", pose, 0.9)], [], []],
                           {"crate": ((0, 0, 0), 0.3)})
    assert m["kept"] == [(0, 0)] and m["outside_core"] == 1 and m["duplicates"] == 0
    with pytest.raises(core.InfermodError, match="overlap"):
        core.tile_cloud(pts, overlap=0.0)
