"""The "Infer" tab in the 3D viewport's sidebar."""
import textwrap

import bpy

from ... import core
from ..operators.analyze_template import INFERMOD_OT_analyze_template
from ..operators.import_cloud import INFERMOD_OT_import_cloud
from ..operators.reconstruct import PANEL_FIELDS, INFERMOD_OT_reconstruct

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
        """Reconstruct (operators/reconstruct.py): templates, main options, the step-mode keys."""
        settings = getattr(context.scene, "infermod_reconstruct", None)
        if settings is None:
            return
        box = layout.box()
        box.label(text="Reconstruct (active point cloud)", icon='MOD_BUILD')
        box.prop(settings, "templates")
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
        op = box.operator(INFERMOD_OT_reconstruct.bl_idname, text="Reconstruct", icon='PLAY')
        op.collection = settings.templates.name if settings.templates is not None else ""
        for name in PANEL_FIELDS:
            setattr(op, name, getattr(settings, name))
