"""pytest setup for the add-on tests: install the built zip into a sandboxed Blender and enable it.

Two ways in, the same tests:

- PyPI bpy (Blender 4.5 as a module) in the venv: ``.venv/bin/python -m pytest -q tests/blender``.
  This file points Blender's user folders at a temporary directory *before* ``import bpy``
  (bpy reads BLENDER_USER_* once, on import), so nothing is written to ~/.config.
- Debian's Blender 3.4: ``blender -b --factory-startup --python-exit-code 1 --python
  tests/blender/run_in_blender.py -- -q tests/blender``. run_in_blender.py makes the sandbox
  (it restarts Blender with BLENDER_USER_* set when they are not) and runs pytest inside Blender.

How the zip is installed: INFERMOD_INSTALL_AS = "extension" (Blender 4.2+ default: through
bpy.ops.extensions.package_install_files into the "user_default" repository, so the package is
bl_ext.user_default.infermod) or "legacy" (Blender 3.4-4.1 default: Preferences > Add-ons >
Install, i.e. bpy.ops.preferences.addon_install, package "infermod").
The zip is INFERMOD_ADDON_ZIP, else dist/infermod-<CMake project version>.zip.
"""
import atexit
import os
import re
import shutil
import sys
import tempfile

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHARED_DATA = os.path.normpath(os.path.join(REPO, "..", "shared", "data"))
TEST_DATA = os.path.join(REPO, "tests", "data")

_USER_DIR_VARS = ("BLENDER_USER_SCRIPTS", "BLENDER_USER_CONFIG", "BLENDER_USER_EXTENSIONS",
                  "BLENDER_USER_DATAFILES", "BLENDER_USER_RESOURCES")


def sandbox_environment(env):
    """Points every Blender user folder in ``env`` at a fresh temporary directory; returns it."""
    root = tempfile.mkdtemp(prefix="infermod-blender-")
    for var in _USER_DIR_VARS:
        env[var] = os.path.join(root, var.split("_")[-1].lower())
    return root


#: True under plain Python with the PyPI bpy module, False inside a Blender executable.
BPY_AS_MODULE = "bpy" not in sys.modules

if BPY_AS_MODULE:  # sandbox the user folders, then import bpy
    if not os.environ.get("BLENDER_USER_SCRIPTS"):
        _root = sandbox_environment(os.environ)
        atexit.register(shutil.rmtree, _root, True)
    try:
        import bpy  # noqa: E402
    except ImportError:
        raise pytest.UsageError("tests/blender needs bpy: run them with the venv's Python "
                                "(.venv/bin/python -m pytest tests/blender, after scripts/setup.sh) "
                                "or inside Blender via tests/blender/run_in_blender.py")
import addon_utils  # noqa: E402
import bpy  # noqa: E402,F811


def _addon_zip():
    explicit = os.environ.get("INFERMOD_ADDON_ZIP")
    if explicit:
        return explicit
    text = open(os.path.join(REPO, "CMakeLists.txt")).read()
    version = re.search(r"project\s*\(\s*\w+[^)]*?\bVERSION\s+([0-9.]+)", text, re.S).group(1)
    return os.path.join(REPO, "dist", "infermod-%s.zip" % version)


def _install_mode():
    mode = os.environ.get("INFERMOD_INSTALL_AS")
    if mode is None:
        mode = "extension" if bpy.app.version >= (4, 2, 0) else "legacy"
    if mode not in ("extension", "legacy"):
        raise pytest.UsageError("INFERMOD_INSTALL_AS must be 'extension' or 'legacy', got %r" % mode)
    if mode == "extension" and bpy.app.version < (4, 2, 0):
        raise pytest.UsageError("extensions need Blender 4.2+, this is %s" % bpy.app.version_string)
    return mode


def _check_sandboxed():
    """Refuse to install into the real user folders."""
    scripts = bpy.utils.user_resource('SCRIPTS')
    home_config = os.path.join(os.path.expanduser("~"), ".config", "blender")
    if os.path.realpath(scripts).startswith(os.path.realpath(home_config)):
        raise pytest.UsageError("Blender's user scripts folder is %s: set BLENDER_USER_SCRIPTS / "
                                "BLENDER_USER_CONFIG to a temporary folder (run_in_blender.py does)" % scripts)


def install_addon():
    """Installs and enables the zip; returns (module name, install mode)."""
    zip_path = _addon_zip()
    if not os.path.isfile(zip_path):
        raise pytest.UsageError("%s is missing: run `python3 build_addon.py` first" % zip_path)
    _check_sandboxed()
    mode = _install_mode()
    if mode == "extension":
        result = bpy.ops.extensions.package_install_files(
            filepath=zip_path, repo="user_default", enable_on_install=True)
        module = "bl_ext.user_default.infermod"
    else:
        result = bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
        module = "infermod"
        if result == {'FINISHED'}:
            result = bpy.ops.preferences.addon_enable(module=module)
    if result != {'FINISHED'} or addon_utils.check(module) != (True, True):
        raise pytest.UsageError("installing %s as %s failed: %s, addon_utils.check=%s"
                                % (zip_path, mode, result, addon_utils.check(module)))
    return module, mode, zip_path


_ADDON = None


def pytest_report_header(config):
    global _ADDON
    if _ADDON is None:
        _ADDON = install_addon()
    module, mode, zip_path = _ADDON
    return ["Blender %s (Python %s), add-on %s installed as %s from %s"
            % (bpy.app.version_string, sys.version.split()[0], module, mode, os.path.relpath(zip_path, REPO))]


@pytest.fixture(scope="session")
def addon():
    """(module name, install mode) of the installed, enabled add-on."""
    global _ADDON
    if _ADDON is None:
        _ADDON = install_addon()
    return _ADDON[0], _ADDON[1]


@pytest.fixture(scope="session")
def addon_zip():
    """The zip the session installs."""
    return _addon_zip()


@pytest.fixture(scope="session")
def addon_core(addon):
    """The installed add-on's own core module (infermod.core or bl_ext.<repo>.infermod.core)."""
    import importlib
    return importlib.import_module(addon[0] + ".core")


@pytest.fixture(scope="session")
def bpy_as_module():
    """True under the PyPI bpy module, False inside a Blender executable."""
    return BPY_AS_MODULE


@pytest.fixture
def shared_data():
    """Maps a path under ../shared/data to an absolute path; skips when the folder is absent."""
    def get(relative):
        path = os.path.join(SHARED_DATA, relative)
        if not os.path.exists(path):
            pytest.skip("../shared/data/%s is absent (a fresh clone without the team's data)" % relative)
        return path
    return get


@pytest.fixture
def clean_scene():
    """Removes the objects and meshes a test created, so tests do not see each other's."""
    before_objects = set(bpy.data.objects)
    before_meshes = set(bpy.data.meshes)
    yield
    for ob in [o for o in bpy.data.objects if o not in before_objects]:
        bpy.data.objects.remove(ob)
    for me in [m for m in bpy.data.meshes if m not in before_meshes]:
        bpy.data.meshes.remove(me)


def run_windowed(script, args, addon, addon_zip, timeout):
    """Runs tests/blender/<script> in a windowed Blender under Xvfb with --enable-event-simulate
    (the modal paths need a window) and returns its stdout. Skips where that cannot run: under
    the bpy module (no windows), without xvfb-run, or when the session installed the add-on as
    an extension (the windowed scripts install the zip as a legacy add-on)."""
    import subprocess

    if not bpy.app.binary_path or not os.path.basename(bpy.app.binary_path).startswith("blender"):
        pytest.skip("needs a Blender executable (the bpy module has no windows)")
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run is not installed")
    if addon[1] != "legacy":
        pytest.skip("the windowed helper installs the zip as a legacy add-on")
    root = tempfile.mkdtemp(prefix="infermod-modal-")
    env = dict(os.environ, INFERMOD_ADDON_ZIP=addon_zip,
               BLENDER_USER_SCRIPTS=os.path.join(root, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(root, "config"))
    try:
        return subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", bpy.app.binary_path,
                               "--factory-startup", "--enable-event-simulate", "--python",
                               os.path.join(os.path.dirname(os.path.abspath(__file__)), script), "--"] + list(args),
                              env=env, capture_output=True, text=True, timeout=timeout).stdout
    finally:
        shutil.rmtree(root, ignore_errors=True)
