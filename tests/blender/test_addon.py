"""The installed add-on inside Blender: registration, imports of real and made-up clouds,
failure without side effects, and a 1M-point import (its speed is in bench/). See conftest.py for how it is installed."""
import os
import re
import types

import addon_utils
import bpy
import numpy as np
import pytest

TEST_DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data")
SMALL_PLY = os.path.join(TEST_DATA, "small_cloud_normals_colors.ply")


# --- helpers ---------------------------------------------------------------------------------

def read_ascii_ply(path):
    """An independent reader for the small test file: (positions, normals, uchar colors)."""
    with open(path) as f:
        lines = f.read().splitlines()
    end = lines.index("end_header")
    count = int(next(l.split()[2] for l in lines[:end] if l.startswith("element vertex")))
    table = np.array([l.split() for l in lines[end + 1:end + 1 + count]], dtype=np.float64)
    return table[:, 0:3], table[:, 3:6], table[:, 6:9]


def ply_header_vertex_count(path):
    with open(path, "rb") as f:
        for raw in f:
            line = raw.decode("ascii", "replace").strip()
            if line.startswith("element vertex"):
                return int(line.split()[2])
            if line == "end_header":
                break
    raise AssertionError("no 'element vertex' line in %s" % path)


def write_xyz(path, points):
    np.savetxt(path, points, fmt="%.7f")


def sphere(n, radius, center, seed):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.asarray(center) + radius * d, d


def import_cloud(path, **kw):
    result = bpy.ops.infermod.import_cloud(filepath=str(path), **kw)
    assert result == {'FINISHED'}
    ob = bpy.context.view_layer.objects.active
    assert ob is not None and ob.type == 'MESH'
    return ob


def positions(ob):
    me = ob.data
    a = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", a)
    return a.reshape(-1, 3)


def vector_attribute(ob, name):
    attr = ob.data.attributes[name]
    assert attr.data_type == 'FLOAT_VECTOR' and attr.domain == 'POINT'
    a = np.empty(len(attr.data) * 3, dtype=np.float32)
    attr.data.foreach_get("vector", a)
    return a.reshape(-1, 3)


def color_attribute(ob, name):
    attr = ob.data.attributes[name]
    assert attr.data_type == 'FLOAT_COLOR' and attr.domain == 'POINT'
    a = np.empty(len(attr.data) * 4, dtype=np.float32)
    attr.data.foreach_get("color", a)
    return a.reshape(-1, 4)


def data_counts():
    return {name: len(getattr(bpy.data, name)) for name in ("objects", "meshes", "materials", "node_groups")}


# --- registration ----------------------------------------------------------------------------

def test_addon_is_enabled(addon):
    module, mode = addon
    assert addon_utils.check(module) == (True, True)
    assert module == ("bl_ext.user_default.infermod" if mode == "extension" else "infermod")


def test_operator_is_registered(addon):
    rna = bpy.ops.infermod.import_cloud.get_rna_type()
    assert rna.identifier == "INFERMOD_OT_import_cloud"
    props = rna.properties
    for name in ("filepath", "estimate_normals", "k", "voxel_size", "remove_outliers", "point_radius"):
        assert name in props, name
    assert props["estimate_normals"].default is True
    assert props["k"].default == 16
    assert props["voxel_size"].default == 0.0
    assert props["remove_outliers"].default is False
    assert props["filter_glob"].default == "*.ply;*.pcd;*.xyz;*.pts;*.txt;*.csv;*.asc"
    assert {'REGISTER', 'UNDO'} <= set(bpy.types.INFERMOD_OT_import_cloud.bl_options)


def test_drag_and_drop_imports_point_clouds_on_4_1(addon, clean_scene, tmp_path):
    """Blender 4.1+ imports a .ply/.pcd/.xyz dropped on the 3D view through the add-on's file
    handler; 3.4 has no file handlers, and the add-on loads without one."""
    if not hasattr(bpy.types, "FileHandler"):
        assert not hasattr(bpy.types, "INFERMOD_FH_import_cloud")
        pytest.skip("Blender %s has no file handlers (4.1+)" % bpy.app.version_string)
    handler = bpy.types.INFERMOD_FH_import_cloud
    assert handler.bl_import_operator == "infermod.import_cloud"
    assert set(handler.bl_file_extensions.split(";")) == {".ply", ".pcd", ".xyz"}
    assert handler.poll_drop(types.SimpleNamespace(area=types.SimpleNamespace(type='VIEW_3D')))
    assert not handler.poll_drop(types.SimpleNamespace(area=types.SimpleNamespace(type='IMAGE_EDITOR')))
    assert not handler.poll_drop(types.SimpleNamespace(area=None))
    # A drop invokes the operator with the file named; without a window it runs at once.
    P, _ = sphere(500, 1.0, (0.0, 0.0, 0.0), seed=4)
    path = tmp_path / "dropped.xyz"
    np.savetxt(path, P, fmt="%.7f")
    assert bpy.ops.infermod.import_cloud('INVOKE_DEFAULT', filepath=str(path)) == {'FINISHED'}
    ob = bpy.context.view_layer.objects.active
    assert ob.name == "dropped" and len(ob.data.vertices) == 500


def test_description_names_the_three_tools(addon):
    """What Preferences shows: bl_info's description (legacy add-on) or the manifest's tagline (extension)."""
    import sys
    description = addon_utils.module_bl_info(sys.modules[addon[0]])["description"]
    for word in ("Reconstruct", "generate", "pile"):
        assert word in description, description


def test_panel_is_registered(addon):
    panel = bpy.types.INFERMOD_PT_main
    assert panel.bl_space_type == 'VIEW_3D' and panel.bl_region_type == 'UI'
    assert panel.bl_category == "Infer"
    import importlib
    ui = importlib.import_module(addon[0] + ".blender.ui.panel")
    assert ui.native_failure() is None  # the panel shows no error: the native module loaded


def test_every_panel_and_menu_button_is_a_registered_operator(addon):
    import importlib
    import inspect
    names = set()
    for module in ("ui.panel", "ui.generate_panel", "menus"):
        source = inspect.getsource(importlib.import_module(addon[0] + ".blender." + module))
        names |= set(re.findall(r"\"(infermod\.[a-z_]+)\"", source))
    assert len(names) >= 10, names
    for name in sorted(names):
        group, op = name.split(".")
        getattr(getattr(bpy.ops, group), op).get_rna_type()  # raises for an unknown operator


class RecordingLayout:
    """Stands in for a UILayout: records the operators and menus a draw function puts in it."""

    def __init__(self):
        self.operators, self.menus = [], []

    def operator(self, idname, **kw):
        self.operators.append(idname)
        return types.SimpleNamespace()

    def menu(self, idname, **kw):
        self.menus.append(idname)

    def separator(self, **kw):
        pass


def drawn_by_addon(menu, addon):
    """What the add-on's draw functions appended to ``menu`` put into it (operators, submenus)."""
    layout = RecordingLayout()
    funcs = [f for f in getattr(bpy.types, menu)._dyn_ui_initialize()
             if getattr(f, "__module__", "").startswith(addon[0] + ".")]
    for f in funcs:
        f(types.SimpleNamespace(layout=layout), bpy.context)
    return funcs, layout


def test_tools_are_in_blenders_menus_where_f3_finds_them(addon):
    """F3 (menu search) finds what the menus hold: every tool is in Object > Infer, the generator
    curves in Add > Curve, the cloud import in File > Import, the collision export in File > Export."""
    funcs, layout = drawn_by_addon("VIEW3D_MT_object", addon)
    assert funcs and layout.menus == ["INFERMOD_MT_object"]
    infer = RecordingLayout()
    bpy.types.INFERMOD_MT_object.draw(types.SimpleNamespace(layout=infer), bpy.context)
    assert {"infermod.reconstruct", "infermod.generate", "infermod.pile", "infermod.settle", "infermod.push",
            "infermod.analyze_template", "infermod.export_physics"} <= set(infer.operators)
    assert drawn_by_addon("VIEW3D_MT_curve_add", addon)[1].operators == ["infermod.make_curve"] * 3
    assert drawn_by_addon("TOPBAR_MT_file_import", addon)[1].operators == ["infermod.import_cloud"]
    assert drawn_by_addon("TOPBAR_MT_file_export", addon)[1].operators == ["infermod.export_physics"]
    # what F3 and the tooltips show: a name and a description for each
    for name in set(infer.operators) | {"infermod.make_curve", "infermod.import_cloud"}:
        rna = getattr(bpy.ops.infermod, name.split(".")[1]).get_rna_type()
        assert rna.name and len(rna.description) > 20, name


def test_preferences_set_the_cache_folder_and_threads(addon, tmp_path):
    import importlib
    prefs = bpy.context.preferences.addons[addon[0]].preferences
    assert {"cache_folder", "threads", "default_units"} <= set(prefs.bl_rna.properties.keys())
    prior_cache = importlib.import_module(addon[0] + ".blender.prior_cache")
    default = prior_cache.cache_path()
    before = os.environ.get("INFERMOD_THREADS")
    try:
        prefs.cache_folder = str(tmp_path)
        assert prior_cache.cache_path() == os.path.join(str(tmp_path), "template_priors.bin")
        prefs.threads = 3
        assert os.environ.get("INFERMOD_THREADS") == "3"
    finally:
        prefs.cache_folder = ""
        prefs.threads = 0
    assert prior_cache.cache_path() == default
    assert os.environ.get("INFERMOD_THREADS") == before


# --- imports ---------------------------------------------------------------------------------

def test_small_cloud_keeps_file_normals_and_colors(addon, addon_core, clean_scene):
    P, N, C = read_ascii_ply(SMALL_PLY)
    # The trap: Blender's own vertex normals of loose vertices are normalize(position).
    radial = P / np.linalg.norm(P, axis=1, keepdims=True)
    assert np.abs(np.sum(radial * N, axis=1)).mean() < 0.9, "test data normals must not be ~ positions"

    ob = import_cloud(SMALL_PLY)
    assert len(ob.data.vertices) == 300
    np.testing.assert_allclose(positions(ob), P, atol=1e-6)
    np.testing.assert_allclose(vector_attribute(ob, "infer_normal"), N, atol=1e-6)

    rgba = color_attribute(ob, "infer_color")
    expected = addon_core.read_point_cloud(SMALL_PLY).colors  # the core's color convention
    np.testing.assert_allclose(rgba[:, :3], expected, atol=1e-6)
    np.testing.assert_array_equal(rgba[:, 3], 1.0)
    # ... and that convention is monotonic in the file's bytes, channel by channel.
    for ch in range(3):
        order = np.argsort(C[:, ch], kind="stable")
        assert np.all(np.diff(rgba[order, ch]) >= -1e-7)

    mod = ob.modifiers["Mesh to Points"]
    assert mod.type == 'NODES'
    assert any(n.bl_idname == 'GeometryNodeMeshToPoints' for n in mod.node_group.nodes)
    # Evaluated: the modifier turns the mesh into a point cloud that still carries the attributes.
    dg = bpy.context.evaluated_depsgraph_get()
    clouds = [inst.object for inst in dg.object_instances
              if inst.object.type == 'POINTCLOUD' and inst.object.original == ob]
    assert clouds, "no evaluated point cloud for the imported object"
    assert len(clouds[0].data.points) == 300
    assert {"infer_normal", "infer_color"} <= set(clouds[0].data.attributes.keys())
    assert clouds[0].data.materials[0].name == "infermod Point Color"


def test_normals_are_estimated_when_the_file_has_none(addon, clean_scene, tmp_path):
    center = (1.5, -0.5, 2.0)  # off the origin, so Blender's own vertex normals would be wrong
    P, radial = sphere(3000, 0.4, center, seed=3)
    path = tmp_path / "sphere.xyz"
    write_xyz(path, P)
    ob = import_cloud(path, k=16)
    assert len(ob.data.vertices) == 3000
    assert "infer_color" not in ob.data.attributes
    n = vector_attribute(ob, "infer_normal")
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-4)
    dots = np.sum(n * radial, axis=1)
    assert np.mean(np.abs(dots) > 0.9) > 0.99  # PCA normals of a sphere are radial ...
    assert np.mean(dots > 0) > 0.99  # ... and propagation orients a closed scan outward


def test_no_normal_attribute_when_estimation_is_off(addon, clean_scene, tmp_path):
    P, _ = sphere(500, 1.0, (0.3, 0.2, 0.1), seed=4)
    path = tmp_path / "sphere.xyz"
    write_xyz(path, P)
    ob = import_cloud(path, estimate_normals=False)
    assert len(ob.data.vertices) == 500
    assert "infer_normal" not in ob.data.attributes


def test_too_few_points_for_normals_still_import(addon, clean_scene, tmp_path):
    path = tmp_path / "five.xyz"
    write_xyz(path, np.arange(15, dtype=np.float64).reshape(5, 3) * [1.0, 0.5, 0.25])
    ob = import_cloud(path, k=16)
    assert len(ob.data.vertices) == 5
    assert "infer_normal" not in ob.data.attributes


def test_voxel_downsampling_and_outlier_removal(addon, clean_scene, tmp_path):
    center = np.array([0.0, 1.0, 0.0])
    P, _ = sphere(4000, 0.5, center, seed=5)
    rng = np.random.default_rng(6)
    far = center + rng.uniform(3.0, 5.0, size=(20, 3)) * rng.choice([-1.0, 1.0], size=(20, 3))
    path = tmp_path / "noisy.xyz"
    write_xyz(path, np.vstack([P, far]))

    ob = import_cloud(path, remove_outliers=True, estimate_normals=False)
    kept = positions(ob)
    assert np.linalg.norm(kept - center, axis=1).max() < 0.6, "an outlier survived"
    assert len(kept) >= 0.95 * 4000

    ob = import_cloud(path, voxel_size=0.1, estimate_normals=False)
    assert 20 < len(ob.data.vertices) < 4000


def test_progress_reaches_one(addon, tmp_path):
    import importlib
    pipeline = importlib.import_module(addon[0] + ".blender.cloud_pipeline")
    P, _ = sphere(1000, 1.0, (2.0, 0.0, 0.0), seed=8)
    path = tmp_path / "sphere.xyz"
    write_xyz(path, P)
    seen = []
    cloud = pipeline.prepare_cloud(str(path), pipeline.ImportOptions(), progress=lambda f, m: seen.append(f))
    assert len(cloud) == 1000 and cloud.normals_source == "estimated (propagation)"
    assert seen and seen[-1] == pytest.approx(1.0)
    assert all(b >= a - 1e-9 for a, b in zip(seen, seen[1:])), "progress went backwards"


def test_milk_carton_scene(addon, clean_scene, shared_data):
    path = shared_data("pcl/milk_cartoon_all_small_clorox.pcd")
    ob = import_cloud(path)
    assert len(ob.data.vertices) == 241407
    assert "infer_color" in ob.data.attributes
    # Normals were estimated and oriented towards the file's VIEWPOINT (the camera at 0,0,0).
    n = vector_attribute(ob, "infer_normal")
    p = positions(ob)
    assert np.mean(np.sum(n * (0.0 - p), axis=1) >= 0.0) > 0.999


def test_bunny_scan(addon, clean_scene, shared_data):
    path = shared_data("bunny/bun000_scan.ply")
    ob = import_cloud(path, estimate_normals=False)
    assert len(ob.data.vertices) == ply_header_vertex_count(path)


# --- failures leave the scene as it was ------------------------------------------------------

BAD_FILES = {
    "truncated.ply": "ply\nformat ascii 1.0\nelement vertex 10\nproperty float x\nproperty float y\n"
                     "property float z\nend_header\n1 2 3\n4 5\n",
    "garbage.pcd": "this is not a point cloud\n",
    "letters.xyz": "1.0 2.0 3.0\nx y z\n",
    "empty.ply": "",
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_malformed_file_cancels_without_side_effects(addon, tmp_path, name):
    path = tmp_path / name
    path.write_text(BAD_FILES[name])
    before = data_counts()
    # A report of type ERROR makes bpy.ops raise RuntimeError carrying the message; the
    # operator returned CANCELLED (a FINISHED operator does not raise).
    with pytest.raises(RuntimeError) as info:
        bpy.ops.infermod.import_cloud(filepath=str(path))
    assert str(info.value).strip(), "the error report has no message"
    assert data_counts() == before

    # The same execute() called directly, to see its return value and its report.
    reports = []
    op = bpy.types.INFERMOD_OT_import_cloud
    fake_self = types.SimpleNamespace(filepath=str(path), estimate_normals=True, k=16, voxel_size=0.0,
                                      remove_outliers=False, point_radius=0.0, bl_label=op.bl_label, _browsed=False,
                                      report=lambda kind, message: reports.append((kind, message)))
    for method in ("job", "job_done", "user_errors", "_failed", "_cancelled"):
        setattr(fake_self, method, types.MethodType(getattr(op, method), fake_self))
    assert op.execute(fake_self, bpy.context) == {'CANCELLED'}
    assert len(reports) == 1 and reports[0][0] == {'ERROR'} and name in reports[0][1]
    assert data_counts() == before


def test_missing_file_cancels_with_a_clear_message(addon, tmp_path):
    before = data_counts()
    missing = tmp_path / "no_such_cloud.ply"
    with pytest.raises(RuntimeError, match=re.escape("no_such_cloud.ply")):
        bpy.ops.infermod.import_cloud(filepath=str(missing))
    assert data_counts() == before


# --- speed -----------------------------------------------------------------------------------

def write_binary_ply(path, P, N):
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\n" % len(P) +
              "".join("property float %s\n" % a for a in ("x", "y", "z", "nx", "ny", "nz")) + "end_header\n")
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        np.hstack([P, N]).astype("<f4").tofile(f)


def test_one_million_points_import_keeps_every_point_and_normal(addon, clean_scene, tmp_path):
    # Speed is measured by bench/bench_blender_import.py, not asserted here.
    n = 1_000_000
    P, N = sphere(n, 1.0, (0.5, 0.5, 0.5), seed=9)
    path = tmp_path / "million.ply"
    write_binary_ply(path, P, N)
    ob = import_cloud(path)
    assert len(ob.data.vertices) == n
    np.testing.assert_allclose(vector_attribute(ob, "infer_normal")[::9973], N[::9973], atol=1e-6)
