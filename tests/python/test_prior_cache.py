"""The default prior cache (docs/architecture.md, "The prior cache"): per user, under
XDG_CACHE_HOME (conftest.py points it at a temporary folder), shared by the CLI and Python, and
turned off by "none"."""
import json
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import box_scene as scene  # noqa: E402

from infermod import core  # noqa: E402


def test_the_default_follows_xdg_then_home(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert core.default_prior_cache() == str(tmp_path / "xdg" / "infermod" / "template_priors.bin")
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")  # ignored, as the XDG convention says
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert core.default_prior_cache() == str(tmp_path / "home" / ".cache" / "infermod" / "template_priors.bin")


def test_a_second_cli_run_reuses_the_analysis_and_reports_the_first_runs_cost(tmp_path, private_prior_cache):
    cloud = scene.make_scene(str(tmp_path), resolution=100, views=3)
    args = [scene.CLI, "reconstruct", cloud, "--max-objects", "1", "--no-solids"]
    for name in scene.BOXES:
        args += ["--template", "%s=%s" % (name, tmp_path / (name + ".obj"))]
    cache = private_prior_cache / "infermod" / "template_priors.bin"

    def run(out, *extra):
        r = subprocess.run(args + ["--out", str(tmp_path / out), *extra], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r.stdout, json.loads((tmp_path / out / "RESULT.json").read_text())

    stdout, none = run("none", "--priors-cache", "none")
    assert not cache.exists() and "cache none" in stdout
    stdout, first = run("first")
    assert cache.exists() and str(cache) in stdout and "(cached)" not in stdout
    t = first["timings_s"]
    assert t["first_run"] > 0 and abs(t["warm_total"] - (t["total"] - t["first_run"])) < 1e-9
    assert not any(t["calibration_cached"] for t in first["templates"])
    stdout, second = run("second")
    assert stdout.count("(cached)") == len(scene.BOXES)
    # The calibration is kept beside the priors, for this cloud's density and noise.
    assert stdout.count("seeds on its own scan, cached)") == len(scene.BOXES)
    assert all(t["calibration_cached"] for t in second["templates"])
    assert second["timings_s"]["first_run"] == 0
    assert second["timings_s"]["calibration"] < first["timings_s"]["calibration"]
    assert [o["pose"] for o in second["objects"]] == [o["pose"] for o in first["objects"]] == [o["pose"] for o in none["objects"]]
    assert [t["tol_root"] for t in second["templates"]] == [t["tol_root"] for t in first["templates"]]
    # A later stage's option leaves the calibration cached; one that calibration reads does not.
    stdout, _ = run("later", "--set", "compete.turn_margin=0.02")
    assert stdout.count("seeds on its own scan, cached)") == len(scene.BOXES)
    stdout, fewer = run("fewer", "--set", "calibrate.max_seeds=200")
    assert "seeds on its own scan, cached)" not in stdout and fewer["timings_s"]["first_run"] > 0
    # No temporary file is left behind beside the caches.
    assert sorted(os.listdir(cache.parent)) == sorted([cache.name, cache.name + ".calibration"])
