"""The "Infer" tab in the 3D viewport's sidebar. Buttons name their operators by bl_idname (as
Blender's own UI does), so ui/ imports no operator module; tests/blender/test_addon.py checks
that every name is a registered operator."""
import textwrap

import bpy

from ... import core
from ..reconstruct_settings import copy_panel_settings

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
        layout.operator("infermod.import_cloud", text="Import Point Cloud", icon='IMPORT')
        layout.operator("infermod.analyze_template", text="Analyze Template", icon='MESH_DATA')
        row = layout.row(align=True)  # rigid-body heap
        row.operator("infermod.pile", text="Pile", icon='PHYSICS')
        row.operator("infermod.settle", text="Settle")
        row.operator("infermod.push", text="Push")
        layout.operator("infermod.export_physics", text="Export with Collision", icon='EXPORT')
        self.draw_reconstruct(context, layout)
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

    @staticmethod
    def draw_reconstruct(context, layout):
        """Reconstruct: templates, main options (reconstruct_settings.py), the step-mode keys."""
        settings = getattr(context.scene, "infermod_reconstruct", None)
        if settings is None:
            return
        box = layout.box()
        box.label(text="Reconstruct (active point cloud)", icon='MOD_BUILD')
        box.prop(settings, "templates")
        box.prop(settings, "units")
        row = box.row(align=True)
        row.prop(settings, "output", expand=True)
        box.prop(settings, "removal")
        box.prop(settings, "ground")
        row = box.row(align=True)
        row.prop(settings, "ring")
        row.prop(settings, "max_objects")
        box.prop(settings, "step")
        if settings.step:
            col = box.column(align=True)
            col.label(text="Enter: accept the candidate")
            col.label(text="Backspace / Delete: reject it")
            col.label(text="Esc: cancel (scene unchanged)")
        else:
            box.label(text="Esc cancels (scene unchanged)")
        copy_panel_settings(settings, box.operator("infermod.reconstruct", text="Reconstruct", icon='PLAY'))
