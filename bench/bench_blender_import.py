"""Import speed inside Blender: the add-on's importer against Blender's own PLY importer on the
same 1M-point binary PLY (x y z nx ny nz), in the same Blender process.

Blender's importer is the peer a user has today. Blender 3.4's Python io_mesh_ply drops the
normals of loose vertices; 4.x's C++ importer keeps them in a "normal" attribute. The table says
which happened.

Run in Debian's Blender 3.4 and in PyPI's bpy 4.5 (after scripts/setup.sh):
    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup --python bench/bench_blender_import.py
    .venv/bin/python bench/bench_blender_import.py
Each writes bench/out/blender_import_<version>.md.
"""
import glob
import os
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
    zips = sorted(glob.glob(os.path.join(REPO, "dist", "infermod-*.zip")), key=os.path.getmtime)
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
    text = "\n".join(lines) + "\n"
    with open(os.path.join(OUT, "blender_import_%s.md" % version.split()[0]), "w") as f:
        f.write(text)
    print(text)


main()
