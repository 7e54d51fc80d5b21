"""Runs pytest inside Blender (Debian's 3.4, or any Blender with pytest importable).

    blender -b --factory-startup --python-exit-code 1 \
        --python tests/blender/run_in_blender.py -- -q tests/blender

Everything after ``--`` goes to pytest. Blender's exit code is pytest's (0 = all passed), so a
failing test fails the run. Nothing is written to ~/.config: when BLENDER_USER_SCRIPTS is not
set, this script starts Blender again with every BLENDER_USER_* folder in a temporary
directory (Blender reads them only at start-up) and removes that directory afterwards.
INFERMOD_INSTALL_AS=legacy|extension and INFERMOD_ADDON_ZIP are passed on (see conftest.py).
"""
import os
import shutil
import subprocess
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def pytest_args():
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else ["-q", HERE]


def rerun_sandboxed(args):
    sys.path.insert(0, HERE)
    from conftest import sandbox_environment  # the same folders the bpy-module run uses

    env = dict(os.environ)
    root = sandbox_environment(env)
    cmd = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
           "--python", os.path.abspath(__file__), "--"] + args
    try:
        return subprocess.call(cmd, env=env, cwd=os.getcwd())
    finally:
        shutil.rmtree(root, ignore_errors=True)


def main():
    args = pytest_args()
    if not os.environ.get("BLENDER_USER_SCRIPTS") or not os.environ.get("BLENDER_USER_CONFIG"):
        sys.exit(rerun_sandboxed(args))
    import pytest

    # No cache folder in the work tree; the conftest sees bpy already imported (inside Blender).
    sys.exit(int(pytest.main(args + ["-p", "no:cacheprovider"])))


main()
