"""Run by test_panel_labels.py inside a windowed Blender under Xvfb (not -b): installs the
add-on, opens the 3D view's sidebar at its default width and draws every Infer panel into a
probe panel of the same region (the sidebar shows one tab at a time and 3.4 has no API to pick
one), with Step Mode on and a reconstructed object active so that every label is drawn. Each
panel's layout is read back with UILayout.introspect(). Also draws three rows of the panel as it
was before the sub-panels, which cut "Reconstruc...point cloud)" and "Max O" at this width, so
the test can check that the measure catches them. Prints one "LABELS-RESULT {json}" line."""
import json
import os
import sys
import types

import bpy
import blf

ZIP = os.environ["INFERMOD_ADDON_ZIP"]
state = {}


def old_rows(layout, context):
    """What the panel drew before its sub-panels (git 2a2f228^), where labels were cut."""
    box = layout.box()
    box.label(text="Reconstruct (active point cloud)", icon='MOD_BUILD')
    settings = context.scene.infermod_reconstruct
    row = layout.row(align=True)
    row.prop(settings, "ring", text="Ring")
    row.prop(settings, "max_objects", text="Max Objects")


class TEST_PT_label_probe(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Item"
    bl_label = "infermod label probe"

    def draw(self, context):
        drawn = []
        for cls in infer_panels():
            col = self.layout.column()
            cls.draw(types.SimpleNamespace(layout=col), context)
            drawn.append(cls.bl_idname)
        old_rows(self.layout.column(), context)
        drawn.append("old")
        state["panels"] = drawn
        state["tree"] = self.layout.introspect()
        state["region_width"] = context.region.width


def infer_panels():
    return sorted((c for c in bpy.types.Panel.__subclasses__() if c.__name__.startswith("INFERMOD_PT")),
                  key=lambda c: c.bl_idname)


def start():
    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    scene = bpy.context.scene
    scene.infermod_reconstruct.step = True
    ob = bpy.context.view_layer.objects.active  # the default cube, dressed as a find
    ob["infer_template"] = "CrackerBox"
    ob["infer_fit_rms"] = 0.00149
    ob["infer_supported_share"] = 0.46
    ob["infer_score"] = 0.0016
    bpy.utils.register_class(TEST_PT_label_probe)
    win = bpy.context.window_manager.windows[0]
    for area in win.screen.areas:
        if area.type == 'VIEW_3D':
            area.spaces[0].show_region_ui = True
            area.tag_redraw()
    bpy.app.timers.register(redraw, first_interval=1.0)


def redraw():
    win = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
        bpy.ops.wm.redraw_timer(type='DRAW_WIN_SWAP', iterations=2)
    if "tree" not in state and state.setdefault("tries", 0) < 20:
        state["tries"] += 1
        return 0.5
    finish()
    return None


def finish():
    style = bpy.context.preferences.ui_styles[0]
    points = style.widget.points
    scale = bpy.context.preferences.system.ui_scale or 1.0
    blf.size(0, points * scale)
    texts = set()

    def collect(item):
        if item.get("draw_string"):
            texts.add(item["draw_string"])
        for c in item.get("items", []):
            collect(c)

    for item in state.get("tree", []):
        collect(item)
    state["text_widths"] = {t: blf.dimensions(0, t)[0] for t in texts}
    state["ui_scale"] = scale
    state["version"] = bpy.app.version_string
    print("LABELS-RESULT " + json.dumps(state))
    sys.stdout.flush()
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(start, first_interval=0.5)
