"""The Generate panel in the "Infer" sidebar tab (dissertation Ch. IV)."""
import bpy

from ..operators.generate import INFERMOD_OT_annotate, INFERMOD_OT_generate, INFERMOD_OT_make_curve


class INFERMOD_PT_generate(bpy.types.Panel):
    bl_idname = "INFERMOD_PT_generate"
    bl_label = "Generate"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Infer"

    def draw(self, context):
        layout = self.layout
        col = layout.column(align=True)
        col.label(text="Annotate (Edit Mode):")
        row = col.row(align=True)
        op = row.operator(INFERMOD_OT_annotate.bl_idname, text="Repeat")
        op.kind = 'REPEAT'
        op = row.operator(INFERMOD_OT_annotate.bl_idname, text="Interchange Part")
        op.kind = 'SWAP'
        row = layout.row(align=True)
        for kind, text in (('HILBERT', "Hilbert"), ('TURTLE', "Turtle"), ('RANDOM', "Random")):
            row.operator(INFERMOD_OT_make_curve.bl_idname, text=text).kind = kind
        layout.operator(INFERMOD_OT_generate.bl_idname, text="Generate", icon='MOD_CURVE')
