"""Menu entries: where Blender users look for tools, and what F3 (menu search) searches.

- Object > Infer: Reconstruct, Analyze Template, Generate, Pile, Settle, Push, Export with Collision
- Add > Curve: the generator curves (Hilbert, turtle walk, random walk)
- File > Import > Point Cloud (infermod); File > Export > Scene with Collision (infermod)

Entries name operators by bl_idname, as the panels do, so this module imports no operator.
"""
import bpy

#: (operator, icon) in the Object > Infer menu, in the order of the three stories.
OBJECT_MENU_OPERATORS = (
    ("infermod.reconstruct", 'MOD_BUILD'),
    ("infermod.analyze_template", 'MESH_DATA'),
    (None, None),
    ("infermod.generate", 'MOD_CURVE'),
    (None, None),
    ("infermod.pile", 'PHYSICS'),
    ("infermod.settle", 'NONE'),
    ("infermod.push", 'NONE'),
    ("infermod.export_physics", 'EXPORT'),
)
CURVE_KINDS = (('HILBERT', "Hilbert Curve"), ('TURTLE', "Turtle Walk Curve"), ('RANDOM', "Random Walk Curve"))


class INFERMOD_MT_object(bpy.types.Menu):
    bl_idname = "INFERMOD_MT_object"
    bl_label = "Infer"

    def draw(self, context):
        layout = self.layout
        # Invoke, as a button does: long runs go modal (progress, Esc), Export opens its file browser.
        layout.operator_context = 'INVOKE_DEFAULT'
        for idname, icon in OBJECT_MENU_OPERATORS:
            if idname is None:
                layout.separator()
            else:
                layout.operator(idname, icon=icon)


def draw_object_menu(self, context):
    self.layout.separator()
    self.layout.menu(INFERMOD_MT_object.bl_idname)


def draw_curve_add(self, context):
    layout = self.layout
    layout.separator()
    for kind, text in CURVE_KINDS:
        layout.operator("infermod.make_curve", text=text, icon='CURVE_PATH').kind = kind


def draw_import(self, context):
    self.layout.operator("infermod.import_cloud", text="Point Cloud (infermod)")


def draw_export(self, context):
    self.layout.operator("infermod.export_physics", text="Scene with Collision (infermod)")


#: (menu type name, draw function) pairs appended on register, removed on unregister.
ENTRIES = (
    ("VIEW3D_MT_object", draw_object_menu),
    ("VIEW3D_MT_curve_add", draw_curve_add),
    ("TOPBAR_MT_file_import", draw_import),
    ("TOPBAR_MT_file_export", draw_export),
)

classes = (INFERMOD_MT_object,)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    for menu, draw in ENTRIES:
        getattr(bpy.types, menu).append(draw)


def unregister():
    for menu, draw in reversed(ENTRIES):
        getattr(bpy.types, menu).remove(draw)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
