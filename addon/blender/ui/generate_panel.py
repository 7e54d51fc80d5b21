"""The Generate panel in the "Infer" sidebar tab (dissertation Ch. IV)."""
import bpy


class INFERMOD_PT_generate(bpy.types.Panel):
    bl_idname = "INFERMOD_PT_generate"
    bl_label = "Generate"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Infer"
    bl_parent_id = "INFERMOD_PT_main"

    def draw(self, context):
        layout = self.layout
        col = layout.column(align=True)
        col.label(text="Annotate (Edit Mode)")
        row = col.row(align=True)
        op = row.operator("infermod.annotate", text="Repeat")
        op.kind = 'REPEAT'
        op = row.operator("infermod.annotate", text="Swap Part")
        op.kind = 'SWAP'
        layout.label(text="New Curve")
        row = layout.row(align=True)
        for kind, text in (('HILBERT', "Hilbert"), ('TURTLE', "Turtle"), ('RANDOM', "Random")):
            row.operator("infermod.make_curve", text=text).kind = kind
        layout.label(text="Generate")
        row = layout.row(align=True)
        row.operator("infermod.generate", text="Samples", icon='MOD_CURVE').solid = 'SAMPLES'
        row.operator("infermod.generate", text="Faces", icon='MOD_CURVE').solid = 'FACES'
