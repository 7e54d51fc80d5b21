"""The other way to install the same zip: under the PyPI bpy module (Blender 4.5) the main run
installs it as an extension; this runs the whole add-on suite again in a fresh process with the
zip installed as a legacy add-on (Preferences > Add-ons > Install), as 4.2+ users may do."""
import os
import subprocess
import sys

import bpy
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.skipif(bpy.app.version < (4, 2, 0), reason="before 4.2 the legacy install is the main run")
@pytest.mark.skipif("INFERMOD_INSTALL_AS" in os.environ, reason="install mode chosen explicitly")
def test_suite_passes_as_legacy_addon(addon, bpy_as_module):
    if not bpy_as_module:
        pytest.skip("inside a Blender executable; run with the PyPI bpy module to test both installs")
    env = {k: v for k, v in os.environ.items() if not k.startswith("BLENDER_USER_")}  # a fresh sandbox
    env["INFERMOD_INSTALL_AS"] = "legacy"
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        os.path.join(HERE, "test_addon.py")],
                       env=env, capture_output=True, text=True, timeout=600)
    summary = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
    print("legacy install under Blender %s: %s" % (bpy.app.version_string, summary))
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
