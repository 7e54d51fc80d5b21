"""Import speed inside Blender: the add-on's importer against Blender's own PLY importer on the
same 1M-point binary PLY (x y z nx ny nz), in the same Blender process.

Blender's importer is the peer a user has today. Blender 3.4's Python io_mesh_ply drops the
normals of loose vertices; 4.x's C++ importer keeps them in a "normal" attribute. The table says
which happened.

Run in Debian's Blender 3.4 and in PyPI's bpy 4.5 (after scripts/setup.sh):
    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup --python bench/bench_blender_import.py [-- --window]
    .venv/bin/python bench/bench_blender_import.py [--window]
Each writes bench/out/blender_import_<version>.md. It also times the import's native stages on
the cloud without normals (read, PCA normals, orientation by propagation: wall and process CPU
seconds), and, when a Blender executable and xvfb-run are at hand, the import as the UI runs it:
a windowed Blender under Xvfb invokes it (a worker thread, tests/blender/import_modal_inner.py)
and reports the longest gap between two 0.02 s main-thread timer ticks while it runs, against
the same window's idle gap and the synchronous import's time (one gap as long as the import).
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

if "bpy" not in sys.modules:  # PyPI bpy: keep Blender's user folders out of ~/.config
    os.environ.setdefault("BLENDER_USER_SCRIPTS", tempfile.mkdtemp(prefix="infermod-bench-"))
import bpy  # noqa: E402  (first: the bpy module puts addon_utils on sys.path)
import addon_utils  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
OUT = os.path.join(HERE, "out")
N = 1_000_000


def install_addon():
    zips = [os.environ["INFERMOD_ADDON_ZIP"]] if os.environ.get("INFERMOD_ADDON_ZIP") else \
        sorted(glob.glob(os.path.join(REPO, "dist", "infermod-*.zip")), key=os.path.getmtime)
    if not zips:
        raise SystemExit("no dist/infermod-*.zip: run scripts/setup.sh (or python3 build_addon.py) first")
    bpy.ops.preferences.addon_install(filepath=zips[-1], overwrite=True)
    addon_utils.enable("infermod", default_set=True)


def write_cloud(path, with_normals):
    rng = np.random.default_rng(0)
    d = rng.normal(size=(N, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    cols = [d + 0.5, d] if with_normals else [d + 0.5]
    names = ("x", "y", "z", "nx", "ny", "nz")[: 3 * len(cols)]
    header = "ply\nformat binary_little_endian 1.0\nelement vertex %d\n%send_header\n" % (
        N, "".join("property float %s\n" % a for a in names))
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        np.hstack(cols).astype("<f4").tofile(f)


def clear():
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    for me in list(bpy.data.meshes):
        bpy.data.meshes.remove(me)


def peer_kept_normals():
    """True when the last import left a mesh with a "normal" point attribute."""
    return any("normal" in ob.data.attributes for ob in bpy.data.objects if ob.type == 'MESH')


def timed(call, repeats=3, before_clear=None):
    best, best_cpu = float("inf"), float("nan")
    for _ in range(repeats):
        if before_clear:
            before_clear()
        clear()
        c, t = time.process_time(), time.perf_counter()
        result = call()
        wall = time.perf_counter() - t
        if result != {'FINISHED'}:
            raise SystemExit("import failed: %s" % result)
        if wall < best:
            best, best_cpu = wall, time.process_time() - c
    if before_clear:
        before_clear()
    clear()
    return best, best_cpu


def blender_ply_import(path):
    if hasattr(bpy.ops.wm, "ply_import"):
        try:
            bpy.ops.wm.ply_import.get_rna_type()
            return lambda: bpy.ops.wm.ply_import(filepath=path)  # 3.6+: C++ importer
        except KeyError:
            pass
    return lambda: bpy.ops.import_mesh.ply(filepath=path)  # 3.4: the Python io_mesh_ply add-on


def stage_split(path, repeats=2):
    """Best-of wall and CPU seconds of each native stage of an import that estimates normals."""
    from infermod import core
    best = {}
    for _ in range(repeats):
        times = []
        w, c = time.perf_counter(), time.process_time()
        cloud = core.read_point_cloud(path)
        times.append(("read", w, c))
        w, c = time.perf_counter(), time.process_time()
        n = core.estimate_normals(cloud.positions, k=16, orient="none")
        times.append(("PCA normals (k=16)", w, c))
        w, c = time.perf_counter(), time.process_time()
        core.orient_normals_by_propagation(cloud.positions, n, k=16)
        times.append(("orientation by propagation (k=16)", w, c))
        stamps = times + [("end", time.perf_counter(), time.process_time())]
        for (name, w0, c0), (_, w1, c1) in zip(stamps, stamps[1:]):
            if name not in best or w1 - w0 < best[name][0]:
                best[name] = (w1 - w0, c1 - c0)
    return best


def windowed(path):
    """The UI's import of path in a windowed Blender 3.4 under Xvfb: the IMPORT-RESULT fields,
    or None when no Blender executable or xvfb-run is at hand."""
    blender = bpy.app.binary_path if os.path.basename(bpy.app.binary_path or "").startswith("blender") else shutil.which("blender")
    zips = sorted(glob.glob(os.path.join(REPO, "dist", "infermod-*.zip")), key=os.path.getmtime)
    if not blender or not shutil.which("xvfb-run") or not (zips or os.environ.get("INFERMOD_ADDON_ZIP")):
        return None
    root = tempfile.mkdtemp(prefix="infermod-bench-window-")
    env = dict(os.environ, INFERMOD_ADDON_ZIP=os.environ.get("INFERMOD_ADDON_ZIP") or zips[-1],
               BLENDER_USER_SCRIPTS=os.path.join(root, "scripts"), BLENDER_USER_CONFIG=os.path.join(root, "config"))
    out = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", blender, "--factory-startup",
                          "--enable-event-simulate", "--python",
                          os.path.join(REPO, "tests", "blender", "import_modal_inner.py"), "--", path, "finish"],
                         env=env, capture_output=True, text=True, timeout=1200).stdout
    shutil.rmtree(root, ignore_errors=True)
    m = re.search(r"IMPORT-RESULT (.*)", out)
    if not m:
        raise SystemExit("the windowed import printed no result:\n" + out[-3000:])
    return dict(kv.split("=", 1) for kv in m.group(1).split())


def main():
    install_addon()
    os.makedirs(OUT, exist_ok=True)
    tmp = tempfile.mkdtemp()
    with_n, without_n = os.path.join(tmp, "with_normals.ply"), os.path.join(tmp, "xyz.ply")
    write_cloud(with_n, True)
    write_cloud(without_n, False)
    version = bpy.app.version_string
    rows = []
    ours = timed(lambda: bpy.ops.infermod.import_cloud(filepath=with_n, estimate_normals=False))
    kept = []
    peer = timed(blender_ply_import(with_n), before_clear=lambda: kept.append(peer_kept_normals()))
    peer_note = "keeps the normals" if any(kept) else "drops the normals"
    rows.append(("1M points, x y z nx ny nz (normals from the file)", ours, peer))
    ours = timed(lambda: bpy.ops.infermod.import_cloud(filepath=without_n, estimate_normals=True), repeats=1)
    rows.append(("1M points, x y z; normals estimated (k=16) and oriented by propagation", ours, None))
    split = stage_split(without_n)
    shown = windowed(without_n) if "--window" in sys.argv else None
    load = os.getloadavg()[0]
    lines = ["Blender %s (%s). Command: `%s`. Best of 3 (estimation: 1 run); wall seconds with process CPU seconds in brackets; load average %.1f at the end." % (
                 version, "bpy module" if bpy.app.binary_path == "" else "executable",
                 "python bench/bench_blender_import.py" if bpy.app.binary_path == "" else "blender -b --factory-startup --python bench/bench_blender_import.py", load),
             "",
             "| Blender %s: task | infermod.import_cloud | Blender's PLY importer | peer / infermod |" % version,
             "|---|---|---|---|"]
    for task, (w, c), peer in rows:
        p = "%.2f (%.2f), %s" % (peer[0], peer[1], peer_note) if peer else "- (no normal estimation)"
        ratio = "%.1fx" % (peer[0] / w) if peer else "-"
        lines.append("| %s | %.2f (%.2f) | %s | %s |" % (task, w, c, p, ratio))
    lines += ["", "Native stages of the import without normals (best of 2; wall, CPU in brackets): " +
              ", ".join("%s %.2f (%.2f)" % (name, w, c) for name, (w, c) in split.items()) + "."]
    if shown is not None:
        lines += ["", "In the window (Blender 3.4 under Xvfb, `--window`): the import from the UI took %s s with the "
                  "longest main-thread gap %s s (the idle window's %s s; %s timer ticks); the synchronous import "
                  "(a script's call) took %s s, one gap; same positions and normals: %s." % (
                      shown["seconds"], shown["max_gap"], shown["idle_gap"], shown["ticks"],
                      shown["sync_seconds"], shown["same"])]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(OUT, "blender_import_%s.md" % version.split()[0]), "w") as f:
        f.write(text)
    print(text)


main()
