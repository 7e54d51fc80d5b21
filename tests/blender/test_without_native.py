"""The add-on without its binary (a zip built for another Python, or a broken install) must still
enable, show the reason in the panel, and cancel imports with that reason instead of crashing.

This builds such a zip from the real one (without core/_infermod*.so and core/libs/) and runs
inner_without_native.py against it in a fresh process: a loaded native module cannot be
unloaded from this one."""
import os
import subprocess
import sys
import zipfile

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))


def strip_native(src, dst):
    dropped = 0
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            if "/core/_infermod" in item.filename or "/core/libs/" in item.filename:
                dropped += 1
                continue
            zout.writestr(item, zin.read(item.filename))
    return dropped


def test_addon_without_native_module_explains_itself(addon, addon_zip, bpy_as_module, tmp_path):
    stripped = tmp_path / "infermod-no-native.zip"
    assert strip_native(addon_zip, stripped) >= 1
    env = {k: v for k, v in os.environ.items() if not k.startswith("BLENDER_USER_")}  # fresh sandbox
    env["INFERMOD_ADDON_ZIP"] = str(stripped)
    env["INFERMOD_INSTALL_AS"] = addon[1]
    args = ["-q", "-p", "no:cacheprovider", os.path.join(HERE, "inner_without_native.py")]
    if bpy_as_module:
        cmd = [sys.executable, "-m", "pytest"] + args
    else:
        cmd = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python", os.path.join(HERE, "run_in_blender.py"), "--"] + args
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    assert "1 passed" in r.stdout
