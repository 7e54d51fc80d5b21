"""The "Infer" tab in the 3D viewport's sidebar: a short main panel (the native module's state)
with one sub-panel per story, Import, Reconstruct, Generate (ui/generate_panel.py) and Pile &
Export. Labels stay short and options sit one per row, so nothing is cut at the sidebar's default
width. Buttons name their operators by bl_idname (as Blender's own UI does), so ui/ imports no
operator module; tests/blender/test_addon.py checks that every name is a registered operator."""
import textwrap

import bpy

from ... import core
from ..pile_settings import copy_panel_settings as copy_pile_settings
from ..reconstruct_settings import copy_panel_settings
from ..wording import length_text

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


class _InferPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Infer"


class INFERMOD_PT_main(_InferPanel, bpy.types.Panel):
    bl_idname = "INFERMOD_PT_main"
    bl_label = "infermod"

    def draw(self, context):
        layout = self.layout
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


class INFERMOD_PT_import(_InferPanel, bpy.types.Panel):
    bl_idname = "INFERMOD_PT_import"
    bl_label = "Import"
    bl_parent_id = "INFERMOD_PT_main"

    def draw(self, context):
        col = self.layout.column(align=True)
        col.operator("infermod.import_cloud", text="Point Cloud", icon='IMPORT')
        col.operator("infermod.analyze_template", text="Analyze Template", icon='MESH_DATA')


class INFERMOD_PT_reconstruct(_InferPanel, bpy.types.Panel):
    """Reconstruct: templates, main options (reconstruct_settings.py), the step-mode keys."""
    bl_idname = "INFERMOD_PT_reconstruct"
    bl_label = "Reconstruct"
    bl_parent_id = "INFERMOD_PT_main"

    def draw(self, context):
        layout = self.layout
        settings = getattr(context.scene, "infermod_reconstruct", None)
        if settings is None:
            return
        col = layout.column(align=True)
        col.label(text="Templates")
        col.prop(settings, "templates", text="")
        col = layout.column(align=True)
        col.label(text="Units")
        col.prop(settings, "units", text="")
        layout.row(align=True).prop(settings, "output", expand=True)
        col = layout.column(align=True)
        col.label(text="Removal")
        col.row(align=True).prop(settings, "removal", expand=True)
        col = layout.column(align=True)
        col.label(text="Ground")
        col.row(align=True).prop(settings, "ground", expand=True)
        col = layout.column(align=True)
        col.prop(settings, "ring")
        col.prop(settings, "max_objects", text="Max")
        layout.prop(settings, "sweep", text="Sweep")
        layout.prop(settings, "step")
        col = layout.column(align=True)
        if settings.step:
            col.label(text="Enter: accept")
            col.label(text="Backspace: reject")
        col.label(text="Esc: cancel")
        copy_panel_settings(settings, layout.operator("infermod.reconstruct", text="Reconstruct", icon='PLAY'))
        draw_scores(layout, context.active_object)


def draw_scores(layout, ob):
    """The active reconstructed object's scores, in plain words."""
    if ob is None or "infer_template" not in ob:
        return
    col = layout.column(align=True)
    col.label(text=str(ob.get("infer_template")), icon='OBJECT_DATA')
    if "infer_fit_rms" in ob:
        col.label(text="Fit RMS " + length_text(float(ob["infer_fit_rms"]), bpy.context.scene.unit_settings))
    if "infer_supported_share" in ob:
        col.label(text="Supported %d%%" % round(100 * float(ob["infer_supported_share"])))
    if "infer_score" in ob:
        col.label(text="Score %.3g" % float(ob["infer_score"]))


class INFERMOD_PT_pile(_InferPanel, bpy.types.Panel):
    bl_idname = "INFERMOD_PT_pile"
    bl_label = "Pile & Export"
    bl_parent_id = "INFERMOD_PT_main"

    def draw(self, context):
        layout = self.layout
        settings = getattr(context.scene, "infermod_pile", None)
        if settings is not None:
            col = layout.column(align=True)
            col.label(text="Collision")
            col.prop(settings, "shape", text="")
            col = layout.column(align=True)
            col.prop(settings, "batch_size", text="Batch")
            col.prop(settings, "frame_limit", text="Frames")
            col = layout.column(align=True)
            col.prop(settings, "density")
            col.prop(settings, "friction")
            layout.prop(settings, "ground")
        row = layout.row(align=True)
        for idname, text, icon in (("infermod.pile", "Pile", 'PHYSICS'), ("infermod.settle", "Settle", 'NONE'),
                                   ("infermod.push", "Push", 'NONE')):
            op = row.operator(idname, text=text, icon=icon)
            if settings is not None:
                copy_pile_settings(settings, idname, op)
        layout.operator("infermod.export_physics", text="Export with Collision", icon='EXPORT')
