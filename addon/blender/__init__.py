"""The Blender-facing layer: operators, panels, menu entries, preferences. Everything with bpy lives here."""
import bpy

from . import menus
from .operators.analyze_template import INFERMOD_OT_analyze_template
from .operators.import_cloud import FILE_HANDLERS, INFERMOD_OT_import_cloud
from .operators.pile import (INFERMOD_OT_export_physics, INFERMOD_OT_pile, INFERMOD_OT_push,
                             INFERMOD_OT_settle)
from .operators.generate import INFERMOD_OT_annotate, INFERMOD_OT_generate, INFERMOD_OT_make_curve
from .operators.reconstruct import INFERMOD_OT_reconstruct
from .pile_settings import INFERMOD_PG_pile
from .preferences import INFERMOD_AP_preferences, apply_threads
from .reconstruct_settings import INFERMOD_PG_reconstruct
from .ui.generate_panel import INFERMOD_PT_generate
from .ui.panel import INFERMOD_PT_import, INFERMOD_PT_main, INFERMOD_PT_pile, INFERMOD_PT_reconstruct

classes = (
    INFERMOD_AP_preferences,
    INFERMOD_OT_import_cloud,
    INFERMOD_OT_analyze_template,
    INFERMOD_OT_pile,
    INFERMOD_OT_settle,
    INFERMOD_OT_push,
    INFERMOD_OT_export_physics,
    INFERMOD_PG_reconstruct,
    INFERMOD_PG_pile,
    INFERMOD_OT_reconstruct,
    INFERMOD_OT_annotate,
    INFERMOD_OT_make_curve,
    INFERMOD_OT_generate,
    INFERMOD_PT_main,  # the parent before its sub-panels
    INFERMOD_PT_import,
    INFERMOD_PT_reconstruct,
    INFERMOD_PT_generate,
    INFERMOD_PT_pile,
) + FILE_HANDLERS


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.infermod_reconstruct = bpy.props.PointerProperty(type=INFERMOD_PG_reconstruct)
    bpy.types.Scene.infermod_pile = bpy.props.PointerProperty(type=INFERMOD_PG_pile)
    menus.register()
    apply_threads()  # operators apply it again before their core calls, in case the preferences were not loaded yet


def unregister():
    menus.unregister()
    del bpy.types.Scene.infermod_pile
    del bpy.types.Scene.infermod_reconstruct
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
