"""Run only by test_without_native.py, in a fresh Blender whose installed zip has no binary.
(Not named test_*.py, so a normal run of tests/blender does not collect it.)"""
import importlib
import os

import bpy
import pytest

SMALL_PLY = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                         "data", "small_cloud_normals_colors.ply")


def data_counts():
    return {name: len(getattr(bpy.data, name)) for name in ("objects", "meshes", "materials", "node_groups")}


def test_enabled_add_on_reports_why_the_native_module_is_missing(addon):
    panel = importlib.import_module(addon[0] + ".blender.ui.panel")
    reason = panel.native_failure()
    assert reason is not None, "the native module loaded, but the zip should have none"
    assert "_infermod" in reason and "3.11" in reason and "build_addon.py" in reason
    assert bpy.types.INFERMOD_PT_main.bl_category == "Infer"
    assert bpy.ops.infermod.import_cloud.get_rna_type().identifier == "INFERMOD_OT_import_cloud"

    before = data_counts()
    with pytest.raises(RuntimeError, match="native module could not be loaded"):
        bpy.ops.infermod.import_cloud(filepath=SMALL_PLY)
    assert data_counts() == before
