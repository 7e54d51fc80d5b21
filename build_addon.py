#!/usr/bin/env python3
"""Builds the native module and packs the Blender add-on zip.

    python3 build_addon.py                  # configure + build all targets in build/, stage, zip
    python3 build_addon.py --skip-build     # stage + zip from an existing build
    python3 build_addon.py --build-dir DIR  # use another build directory

Steps: configure with Debian's /usr/bin/cmake (the pip cmake 4.x first on PATH rejects some
of Debian's package config files) against /usr/bin/python3.11, the interpreter Debian's
Blender embeds; build with -j2; copy addon/ to <build>/addon_stage/infermod/ with the built
_infermod*.so in infermod/core/; copy the shared libraries a user's machine lacks into
infermod/core/libs/ and point the module (and the libraries) at them with patchelf; check the
staged module imports; write dist/infermod-<version>.zip (top folder infermod/), which installs
both as a legacy add-on (Blender 3.4+) and as an extension (Blender 4.2+).
"""
from __future__ import annotations

import argparse
import ast
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
ADDON_SRC = ROOT / "addon"
PACKAGE = "infermod"
CMAKE = "/usr/bin/cmake"
NINJA = "/usr/bin/ninja"
PYTHON = "/usr/bin/python3.11"

#: Libraries every Linux machine running Blender has; never bundled (glibc parts, the C++
#: runtime Blender itself links, the dynamic loader).
SYSTEM_LIBS = ("libc.so", "libm.so", "libpthread.so", "libdl.so", "librt.so", "ld-linux",
               "libstdc++.so", "libgcc_s.so", "linux-vdso.so")


class BuildError(RuntimeError):
    pass


def run(cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    r = subprocess.run([str(c) for c in cmd], **kw)
    if r.returncode != 0:
        raise BuildError("command failed (exit %d): %s" % (r.returncode, " ".join(map(str, cmd))))
    return r


# --- versions --------------------------------------------------------------------------------

def cmake_version() -> str:
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"project\s*\(\s*\w+[^)]*?\bVERSION\s+([0-9][0-9.]*)", text, re.S)
    if not m:
        raise BuildError("CMakeLists.txt: no project(... VERSION x.y.z) found")
    return m.group(1)


def bl_info_version() -> str:
    tree = ast.parse((ADDON_SRC / "__init__.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "bl_info" for t in node.targets):
            return ".".join(str(v) for v in ast.literal_eval(node.value)["version"])
    raise BuildError("addon/__init__.py: no bl_info found")


def manifest_version() -> str:
    text = (ADDON_SRC / "blender_manifest.toml").read_text()
    try:
        import tomllib
        return tomllib.loads(text)["version"]
    except ImportError:  # Python < 3.11
        m = re.search(r'^version\s*=\s*"([^"]+)"', text, re.M)
        if not m:
            raise BuildError("addon/blender_manifest.toml: no version found")
        return m.group(1)


def checked_version() -> str:
    versions = {"CMakeLists.txt project(VERSION)": cmake_version(),
                "addon/__init__.py bl_info['version']": bl_info_version(),
                "addon/blender_manifest.toml version": manifest_version()}
    if len(set(versions.values())) != 1:
        raise BuildError("version mismatch; make these equal:\n" +
                         "\n".join("  %s = %s" % kv for kv in versions.items()))
    return cmake_version()


# --- build -----------------------------------------------------------------------------------

def configure_and_build(build_dir: Path, jobs: int) -> None:
    for tool in (CMAKE, PYTHON):
        if not Path(tool).exists():
            raise BuildError("%s not found (see scripts/setup.sh)" % tool)
    have_cli = any((ROOT / "native" / "cli").glob("*.cpp"))
    cmd = [CMAKE, "-S", ROOT, "-B", build_dir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
           "-DPython3_EXECUTABLE=" + PYTHON, "-DINFERMOD_BUILD_PYTHON=ON",
           "-DINFERMOD_BUILD_CLI=" + ("ON" if have_cli else "OFF")]
    if Path(NINJA).exists():
        cmd.append("-DCMAKE_MAKE_PROGRAM=" + NINJA)
    if not have_cli:
        print("note: native/cli/ has no sources yet; configuring with INFERMOD_BUILD_CLI=OFF")
    run(cmd)
    run([CMAKE, "--build", build_dir, "-j", str(jobs)])


def find_module(build_dir: Path) -> Path:
    found = sorted(build_dir.glob("native/_infermod*.so")) or sorted(
        p for p in build_dir.rglob("_infermod*.so") if "addon_stage" not in p.parts)
    if not found:
        raise BuildError("no _infermod*.so under %s; build first (drop --skip-build)" % build_dir)
    if len(found) > 1:
        print("note: several modules found, using %s" % found[0])
    return found[0]


# --- stage -----------------------------------------------------------------------------------

def stage(build_dir: Path, module: Path) -> Path:
    stage_root = build_dir / "addon_stage"
    if stage_root.exists():
        shutil.rmtree(stage_root)
    dest = stage_root / PACKAGE
    # Any _infermod*.so a developer dropped into addon/core/ is ignored: the zip gets the build's.
    shutil.copytree(ADDON_SRC, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.so", "libs"))
    shutil.copy2(module, dest / "core" / module.name)
    # The user guide, opened from the add-on's preferences.
    (dest / "docs").mkdir()
    shutil.copy2(ROOT / "docs" / "addon.md", dest / "docs" / "addon.md")
    return stage_root


# --- wheels (Blender 4.2+ extension: listed in blender_manifest.toml's ``wheels``) ---------

def manifest_wheels() -> list:
    """The ``./wheels/<file>.whl`` entries of addon/blender_manifest.toml."""
    text = (ADDON_SRC / "blender_manifest.toml").read_text()
    m = re.search(r"^wheels\s*=\s*\[(.*?)\]", text, re.M | re.S)
    return re.findall(r'"\./wheels/([^"]+\.whl)"', m.group(1)) if m else []


def fetch_wheels(build_dir: Path, dest: Path) -> list:
    """Downloads each manifest wheel (pinned by its file name) from PyPI into <build>/wheels/
    (kept between builds) and copies it into the staged add-on's wheels/. A wheel that cannot
    be fetched is dropped from the staged manifest with a warning; the add-on then falls back
    (CoACD: convex hulls instead of decomposition, with a warning in Blender)."""
    cache = build_dir / "wheels"
    cache.mkdir(parents=True, exist_ok=True)
    shipped, missing = [], []
    for name in manifest_wheels():
        wheel = cache / name
        if not wheel.is_file():
            project, version = name.split("-")[:2]
            cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--only-binary=:all:",
                   "--python-version", "3.11", "--platform", "manylinux2014_x86_64",
                   "-d", str(cache), "%s==%s" % (project, version)]
            print("+", " ".join(cmd), flush=True)
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0 or not wheel.is_file():
                print("WARNING: could not download %s from PyPI (%s); the zip ships without it"
                      % (name, (r.stderr.strip().splitlines() or ["pip gave no reason"])[-1]))
                missing.append(name)
                continue
        (dest / "wheels").mkdir(exist_ok=True)
        shutil.copy2(wheel, dest / "wheels" / name)
        shipped.append(name)
    if missing:  # the extension installer refuses a manifest naming files that are absent
        manifest = dest / "blender_manifest.toml"
        text = manifest.read_text()
        for name in missing:
            text = re.sub(r'\s*"\./wheels/%s",?' % re.escape(name), "", text)
        manifest.write_text(text)
    return shipped


def ldd(path: Path):
    """[(soname, resolved path or None)] for every library ``path`` loads, transitively."""
    out = subprocess.run(["ldd", str(path)], capture_output=True, text=True, check=True,
                         env={"PATH": os.environ.get("PATH", "/usr/bin:/bin")}).stdout
    libs = []
    for line in out.splitlines():
        line = line.strip()
        m = re.match(r"(\S+)\s+=>\s+(not found|(\S+)\s+\(0x[0-9a-f]+\))", line)
        if m:
            libs.append((m.group(1), None if m.group(2) == "not found" else m.group(3)))
        elif line and not line.startswith("linux-vdso"):
            libs.append((line.split()[0], line.split()[0]))  # the loader itself
    return libs


def is_system(soname: str) -> bool:
    base = os.path.basename(soname)
    return any(base.startswith(s) for s in SYSTEM_LIBS)


def bundle_libraries(module: Path) -> list:
    """Copies the module's non-system libraries into libs/ and sets the rpaths. Returns them."""
    patchelf = shutil.which("patchelf")
    if patchelf is None:
        raise BuildError("patchelf not found: apt-get install patchelf")
    missing = [name for name, path in ldd(module) if path is None]
    if missing:
        raise BuildError("%s needs libraries that are not installed: %s" % (module.name, ", ".join(missing)))
    libs_dir = module.parent / "libs"
    bundled = []
    for soname, path in ldd(module):
        if is_system(soname):
            continue
        libs_dir.mkdir(exist_ok=True)
        target = libs_dir / soname
        shutil.copy2(os.path.realpath(path), target)  # the real file, under the name the loader asks for
        os.chmod(target, 0o755)
        bundled.append((soname, path, target))
    for soname, path, _ in bundled:
        copy_license(soname, path, libs_dir)
    # $ORIGIN/libs for the module, $ORIGIN for each bundled library (they may need each other:
    # DT_RUNPATH applies only to an object's own direct dependencies).
    run([patchelf, "--set-rpath", "$ORIGIN/libs", module])
    for _, _, target in bundled:
        run([patchelf, "--set-rpath", "$ORIGIN", target])
    return bundled


def copy_license(soname: str, path: str, libs_dir: Path) -> None:
    """Puts the Debian package's copyright file beside a bundled library (their licenses, e.g.
    oneTBB's Apache-2.0, ask for the notice to travel with the binary)."""
    for candidate in (os.path.realpath(path), path, "/usr" + path):
        r = subprocess.run(["dpkg", "-S", candidate], capture_output=True, text=True)
        if r.returncode == 0:
            package = r.stdout.split(":")[0].strip()
            copyright_file = Path("/usr/share/doc") / package / "copyright"
            if copyright_file.is_file():
                shutil.copy2(copyright_file, libs_dir / ("%s.copyright.txt" % soname))
                return
    print("warning: no license file found for %s (not from a Debian package?)" % soname)


def check_bundle(module: Path, bundled: list) -> None:
    """Every bundled library must now resolve from libs/, not from the system."""
    libs_dir = (module.parent / "libs").resolve()
    resolved = dict(ldd(module))
    for soname, _, _ in bundled:
        where = resolved.get(soname)
        if where is None or Path(where).resolve().parent != libs_dir:
            raise BuildError("%s still resolves %s to %s, not to %s" % (module.name, soname, where, libs_dir))


def check_import(stage_root: Path) -> None:
    """The staged package loads its native module in the interpreter Blender embeds."""
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import %s.core as c; m = c.native(); "
            "print('staged module imports:', m.__file__, 'version', m.__version__)" % PACKAGE)
    r = subprocess.run([PYTHON, "-c", code, str(stage_root)], capture_output=True, text=True)
    if r.returncode != 0:
        raise BuildError("the staged module does not import in %s:\n%s" % (PYTHON, r.stderr.strip()))
    print(r.stdout.strip())


def write_zip(stage_root: Path, zip_path: Path) -> None:
    zip_path.parent.mkdir(parents=True, exist_ok=True)
    if zip_path.exists():
        zip_path.unlink()
    with zipfile.ZipFile(zip_path, "w", zipfile.ZIP_DEFLATED) as zf:
        for path in sorted((stage_root / PACKAGE).rglob("*")):
            if path.is_file():
                zf.write(path, path.relative_to(stage_root).as_posix())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-build", action="store_true", help="stage and zip an existing build")
    ap.add_argument("--build-dir", default=str(ROOT / "build"), help="CMake build directory (default build/)")
    ap.add_argument("--jobs", "-j", type=int, default=2, help="parallel build jobs (default 2)")
    ap.add_argument("--no-import-check", action="store_true",
                    help="zip even if the staged module does not import (for debugging the packaging)")
    args = ap.parse_args(argv)
    build_dir = Path(args.build_dir).resolve()
    try:
        version = checked_version()
        if not args.skip_build:
            configure_and_build(build_dir, args.jobs)
        module = find_module(build_dir)
        stage_root = stage(build_dir, module)
        staged_module = stage_root / PACKAGE / "core" / module.name
        bundled = bundle_libraries(staged_module)
        check_bundle(staged_module, bundled)
        try:
            check_import(stage_root)
        except BuildError as e:
            if not args.no_import_check:
                raise
            print("WARNING (--no-import-check):", e)
        zip_path = ROOT / "dist" / ("%s-%s.zip" % (PACKAGE, version))
        wheels = fetch_wheels(build_dir, stage_root / PACKAGE)
        write_zip(stage_root, zip_path)
    except BuildError as e:
        print("build_addon.py: error:", e, file=sys.stderr)
        return 1
    print("bundled into %s/core/libs/:" % PACKAGE)
    for soname, source, target in bundled:
        print("  %-28s %8.1f KB  (from %s)" % (soname, target.stat().st_size / 1024, source))
    if not bundled:
        print("  (nothing: the module needs only base-system libraries)")
    for name in wheels:
        print("wheel: %s/wheels/%s" % (PACKAGE, name))
    print("wrote %s (%.1f KB)" % (zip_path.relative_to(ROOT), zip_path.stat().st_size / 1024))
    return 0


if __name__ == "__main__":
    sys.exit(main())
