"""The benchmark-harness verbs of the CLI end to end: pile -> scan -> eval, and clear errors."""
import json
import os
import subprocess

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("INFERMOD_CLI", os.path.join(REPO, "build", "native", "infermod"))

if not os.path.exists(CLI):
    pytest.skip("the infermod CLI is missing at %s: run `python3 build_addon.py` first" % CLI, allow_module_level=True)


def run(*args, ok=True):
    r = subprocess.run([CLI] + [str(a) for a in args], capture_output=True, text=True)
    if ok:
        assert r.returncode == 0, r.stderr
    return r


def box_obj(path, size=(1.0, 0.6, 0.3)):
    sx, sy, sz = size
    v = [(x * sx, y * sy, z * sz) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    f = [(1, 3, 2), (2, 3, 4), (5, 6, 7), (6, 8, 7), (1, 2, 5), (2, 6, 5), (3, 7, 4), (4, 7, 8), (1, 5, 3), (3, 5, 7),
         (2, 4, 6), (4, 8, 6)]
    with open(path, "w") as fh:
        fh.writelines("v %g %g %g\n" % p for p in v)
        fh.writelines("f %d %d %d\n" % t for t in f)


def test_pile_scan_eval(tmp_path):
    box_obj(tmp_path / "a.obj")
    box_obj(tmp_path / "b.obj", (0.5, 0.5, 0.5))
    scene = tmp_path / "scene.json"
    run("pile", "--template", "a=%s" % (tmp_path / "a.obj"), "--template", "b=%s" % (tmp_path / "b.obj"),
        "--count", 6, "--mix", "a:2,b:4", "--seed", 3, "--out", scene)
    s = json.loads(scene.read_text())
    assert [o["template"] for o in s["objects"]].count("b") == 4
    assert all(len(o["pose"]) == 16 for o in s["objects"])
    assert s["templates"][0]["path"] == "a.obj"  # relative to the scene's folder

    cloud = tmp_path / "cloud.ply"
    out = run("scan", scene, "--out", cloud, "--views", 3, "--resolution", 64, "--keep", 0.5, "--json", tmp_path / "scan.json").stdout
    assert "points" in out
    info = json.loads((tmp_path / "scan.json").read_text())
    labels = np.loadtxt(tmp_path / "cloud.labels.txt", dtype=int, comments="#")
    assert len(labels) == info["points"]
    assert abs(info["points"] - 0.5 * info["hits"]) <= 1
    assert set(np.unique(labels[:, 0])) <= set(range(-1, 6))
    assert set(np.unique(labels[:, 1])) <= {0, 1, 2}

    # The truth itself as a result: perfect; one object left out and one given the other template: errors.
    perfect = tmp_path / "perfect.json"
    perfect.write_text(json.dumps({"objects": [dict(o, score=1.0) for o in s["objects"]]}))
    run("eval", "--truth", scene, "--result", perfect, "--json", tmp_path / "e1.json")
    e1 = json.loads((tmp_path / "e1.json").read_text())
    assert e1["f1"] == 1.0 and e1["errors"]["total"] == 0

    objs = [dict(o) for o in s["objects"][1:]]
    objs[0]["template"] = "a" if objs[0]["template"] == "b" else "b"
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"objects": objs}))
    out = run("eval", "--truth", scene, "--result", wrong, "--json", tmp_path / "e2.json").stdout
    assert "1 wrong template" in out
    e2 = json.loads((tmp_path / "e2.json").read_text())
    assert e2["errors"]["missed"] == 1 and e2["errors"]["wrong_template"] == 1
    assert e2["truth_objects"][0]["outcome"] == "missed"
    assert e2["truth_objects"][1]["outcome"] == "wrong template"
    assert e2["correct"] == 4 and abs(e2["recall"] - 4 / 6) < 1e-12


def test_malformed_scene_names_the_key(tmp_path):
    box_obj(tmp_path / "a.obj")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"templates": [{"name": "a", "path": "a.obj"}], "objects": [{"template": "a", "pose": [1, 0, 0]}]}))
    r = run("scan", bad, "--out", tmp_path / "c.ply", ok=False)
    assert r.returncode == 1
    assert "objects[0].pose" in r.stderr and "16 numbers" in r.stderr
    r = run("pile", "--template", "nonsense", "--out", tmp_path / "s.json", ok=False)
    assert r.returncode == 1 and "NAME=PATH" in r.stderr


def test_the_options_page_is_the_core_table():
    """docs/options.md lists what `--list-options` lists: the core's one option table."""
    listed = run("reconstruct", "--list-options", "--list-format", "markdown").stdout
    page = open(os.path.join(REPO, "docs", "options.md")).read()
    begin, end = "<!-- begin: infermod reconstruct --list-options --list-format markdown -->\n", "<!-- end -->"
    assert begin in page and end in page, "docs/options.md lost its generated-table markers"
    table = page[page.index(begin) + len(begin):page.index(end)]
    assert table == listed, "docs/options.md is stale: regenerate the table with the command in its markers"


def test_reconstruct_help_shows_what_a_user_needs():
    """--help keeps to about 20 options; --list-options shows the rest, by stage. (23: issue 21
    added --time-limit and --threads, which a user bounding a run on a shared machine needs.)"""
    help_text = run("reconstruct", "--help").stdout
    flags = [line.split()[0] for line in help_text.splitlines() if line.strip().startswith("-")]
    assert len(flags) <= 23, flags
    keys = [line.split()[0] for line in run("reconstruct", "--list-options").stdout.splitlines()]
    assert len(keys) > 100 and len(set(keys)) == len(keys)
    stages = {k.split(".")[0] for k in keys if "." in k}
    assert stages == {"templates", "prepare", "calibrate", "search", "structure", "verify", "compete", "sweep", "remove", "solid"}
    # Options are checked before any file is read.
    some_file = os.path.join(REPO, "README.md")
    bad = run("reconstruct", some_file, "--template", "a=a.obj", "--out", "o", "--set", "search.rnig=1", ok=False)
    assert bad.returncode == 1 and "unknown reconstruct option 'search.rnig'; did you mean search.ring?" in bad.stderr
    bad = run("reconstruct", some_file, "--template", "a=a.obj", "--out", "o", "--set", "search.ring=5", ok=False)
    assert bad.returncode == 1 and "option search.ring must be in [0, 2], got 5" in bad.stderr
