"""The "Infer" tab in the 3D viewport's sidebar."""
import textwrap

import bpy

from ... import core
from ..operators.analyze_template import INFERMOD_OT_analyze_template
from ..operators.import_cloud import INFERMOD_OT_import_cloud

_native_failure = None  # the reason the native module did not load, once known


def native_failure():
    """None when the native module loads, else the reason (a message for the user).

    A failed load is remembered: the panel redraws often, and retrying a broken .so on every
    redraw gains nothing (Python cannot reload a native module without a restart anyway)."""
    global _native_failure
    if _native_failure is None:
        try:
            core.native()
        except core.NativeModuleError as e:
            _native_failure = str(e)
    return _native_failure


class INFERMOD_PT_main(bpy.types.Panel):
    bl_idname = "INFERMOD_PT_main"
    bl_label = "infermod"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Infer"

    def draw(self, context):
        layout = self.layout
        layout.operator(INFERMOD_OT_import_cloud.bl_idname, text="Import Point Cloud", icon='IMPORT')
        layout.operator(INFERMOD_OT_analyze_template.bl_idname, text="Analyze Template", icon='MESH_DATA')
        row = layout.row(align=True)  # rigid-body heap (operators/pile.py)
        row.operator("infermod.pile", text="Pile", icon='PHYSICS')
        row.operator("infermod.settle", text="Settle")
        row.operator("infermod.push", text="Push")
        layout.operator("infermod.export_physics", text="Export with Collision", icon='EXPORT')
        failure = native_failure()
        if failure is not None:
            box = layout.box()
            box.alert = True
            box.label(text="Native module not loaded:", icon='ERROR')
            # Labels do not wrap; split the message so the whole reason is readable.
            for line in textwrap.wrap(failure, width=max(20, int(getattr(context.region, "width", 280) / 7))):
                box.label(text=line)
        else:
            layout.label(text="Core %s" % core.native().__version__, icon='CHECKMARK')
