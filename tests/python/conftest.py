"""pytest setup for the binding tests: import infermod.core from the staged add-on that
build_addon.py writes to build/addon_stage (the same files the zip holds)."""
import atexit
import os
import shutil
import sys
import tempfile

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STAGE = os.path.join(REPO, "build", "addon_stage")
SHARED_DATA = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))

# The default prior cache lives in the user's cache folder; module-scoped fixtures run before any
# function-scoped one could redirect it, so the whole session starts in a folder of its own.
os.environ["XDG_CACHE_HOME"] = tempfile.mkdtemp(prefix="infermod_test_cache_")
atexit.register(shutil.rmtree, os.environ["XDG_CACHE_HOME"], True)

if not os.path.isdir(os.path.join(STAGE, "infermod")):
    raise pytest.UsageError("build/addon_stage/infermod is missing: run `python3 build_addon.py` (or scripts/setup.sh) first")
sys.path.insert(0, STAGE)


@pytest.fixture(autouse=True)
def private_prior_cache(tmp_path_factory, monkeypatch):
    """An empty per-user cache folder for each test: the default prior cache of the CLI and of
    core.reconstruct (XDG_CACHE_HOME/infermod) never touches the real ~/.cache, and no test
    sees the analyses another one left behind. Returns the folder."""
    folder = tmp_path_factory.mktemp("xdg_cache")
    monkeypatch.setenv("XDG_CACHE_HOME", str(folder))
    return folder


@pytest.fixture
def shared_data():
    """Returns a function mapping a path under ../shared/data to an absolute path, skipping the
    test when the team's data folder is absent (a user's fresh clone)."""
    def get(relative):
        path = os.path.join(SHARED_DATA, relative)
        if not os.path.exists(path):
            pytest.skip("../shared/data/%s is absent (fresh clone without the team's data)" % relative)
        return path
    return get


def sphere(n, radius=1.0, center=(0.0, 0.0, 0.0), seed=0):
    """n points uniformly on a sphere and their exact outward normals."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return (np.asarray(center) + radius * d).astype(np.float32), d.astype(np.float32)
