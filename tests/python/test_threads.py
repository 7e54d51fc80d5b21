"""Reconstruct does not depend on the thread count (docs/reconstruct.md): the box scene
(box_scene.py) through `infermod reconstruct --threads 1` and `--threads 2` gives the same
objects at the same poses, with byte-identical solids, and INFERMOD_THREADS is read the same way."""
import glob
import json
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import box_scene as scene  # noqa: E402

if not os.path.exists(scene.CLI):
    pytest.skip("the infermod CLI is missing at %s: run `python3 build_addon.py` first" % scene.CLI, allow_module_level=True)


def run(folder, cloud, out, threads=None, env_threads=None):
    env = dict(os.environ)
    env.pop("INFERMOD_THREADS", None)
    if env_threads is not None:
        env["INFERMOD_THREADS"] = env_threads
    args = [scene.CLI, "reconstruct", cloud, "--out", out]
    # One template: its analysis and calibration are most of the run, and one is enough to compare.
    args += ["--template", "BigBox=%s" % os.path.join(folder, "BigBox.obj")]
    if threads is not None:
        args += ["--threads", str(threads)]
    return subprocess.run(args, capture_output=True, text=True, env=env)


def outcome(out):
    """The objects of RESULT.json (timings left out) and the bytes of every mesh written."""
    with open(os.path.join(out, "RESULT.json")) as fh:
        objects = json.load(fh)["objects"]
    meshes = {}
    for path in sorted(glob.glob(os.path.join(out, "*.ply"))):
        with open(path, "rb") as fh:
            meshes[os.path.basename(path)] = fh.read()
    return objects, meshes


def test_one_and_two_threads_give_byte_identical_results(tmp_path):
    folder = str(tmp_path)
    cloud = scene.make_scene(folder, resolution=100, views=3)
    one, two = str(tmp_path / "one"), str(tmp_path / "two")
    for out, threads in ((one, 1), (two, 2)):
        r = run(folder, cloud, out, threads=threads)
        assert r.returncode == 0, r.stderr
    objects, meshes = outcome(one)
    assert len(objects) >= 2 and len(meshes) >= 2, "the scene should give objects with solids to compare"
    assert outcome(two) == (objects, meshes)


def test_the_thread_count_is_checked():
    small = os.path.join(scene.REPO, "tests", "data", "small_cloud_normals_colors.ply")
    env = dict(os.environ, INFERMOD_THREADS="two")
    r = subprocess.run([scene.CLI, "info", small], capture_output=True, text=True, env=env)
    assert r.returncode == 1 and "INFERMOD_THREADS must be a whole number of threads >= 1 (or unset), got 'two'" in r.stderr
