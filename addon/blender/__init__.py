"""The Blender-facing layer: operators, panels, menu entries. Everything with bpy lives here."""
import bpy

from .operators.analyze_template import INFERMOD_OT_analyze_template
from .operators.import_cloud import INFERMOD_OT_import_cloud, menu_func_import
from .operators.pile import (INFERMOD_OT_export_physics, INFERMOD_OT_pile, INFERMOD_OT_push,
                             INFERMOD_OT_settle)
from .operators.generate import INFERMOD_OT_annotate, INFERMOD_OT_generate, INFERMOD_OT_make_curve
from .ui.generate_panel import INFERMOD_PT_generate
from .operators.reconstruct import INFERMOD_OT_reconstruct
from .reconstruct_settings import INFERMOD_PG_reconstruct
from .ui.panel import INFERMOD_PT_main

classes = (
    INFERMOD_OT_import_cloud,
    INFERMOD_OT_analyze_template,
    INFERMOD_OT_pile,
    INFERMOD_OT_settle,
    INFERMOD_OT_push,
    INFERMOD_OT_export_physics,
    INFERMOD_PG_reconstruct,
    INFERMOD_OT_reconstruct,
    INFERMOD_PT_main,
    INFERMOD_OT_annotate,
    INFERMOD_OT_make_curve,
    INFERMOD_OT_generate,
    INFERMOD_PT_generate,
)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.infermod_reconstruct = bpy.props.PointerProperty(type=INFERMOD_PG_reconstruct)
    bpy.types.TOPBAR_MT_file_import.append(menu_func_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_func_import)
    del bpy.types.Scene.infermod_reconstruct
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
