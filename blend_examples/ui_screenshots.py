"""Blender script behind the README's screenshots of the real UI, one per story, taken in a
windowed Blender (under Xvfb on a machine without a display). Each story is run as a user runs
it, from the 3D view with the "Infer" sidebar tab open, through the operators' modal path
(INVOKE, as the panel's buttons do), and the window is saved when the run has finished, with its
report in the status bar:

1. Reconstruct: the example heap's scan (scripts/example.sh makes it) imported with the add-on,
   its templates in a collection, Reconstruct; the found objects coloured by template, one of
   them active so the panel shows its fit.
2. Pile: the found objects dropped into a settled heap (Pile).
3. Generate: the block template and its bent Bezier curve from
   blend_examples/generate/generate_block_template.blend, Generate with Faces.

Run (needs xvfb-run; scripts/example.sh must have made example_output/scene first):
    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --enable-event-simulate \\
        --python blend_examples/ui_screenshots.py -- dist/infermod-0.1.0.zip \\
        example_output/scene/cloud.ply example_output/scene/templates docs/images
Writes OUT_DIR/ui_reconstruct.png, ui_pile.png and ui_generate.png, and prints one
"infermod: ..." line per story. Exits with status 1 when a story fails. The README's copies in
docs/images/ are these, reduced to 192 colors with Pillow (`Image.quantize`, no dithering) to
a third of the size.
"""
import math
import os
import sys
import traceback

import bpy
from mathutils import Euler

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from render_common import template_collection  # noqa: E402

COLORS = [(0.85, 0.4, 0.15, 1), (0.2, 0.5, 0.85, 1), (0.35, 0.75, 0.35, 1), (0.8, 0.75, 0.25, 1)]
BLOCK = os.path.join(HERE, "generate", "generate_block_template.blend")
WAIT_LIMIT_S = 600


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 4:
        raise SystemExit("usage: blender --python ui_screenshots.py -- ADDON.zip CLOUD TEMPLATE_DIR OUT_DIR")
    return [os.path.abspath(a) for a in argv]


def window():
    return bpy.context.window_manager.windows[0]


def view3d():
    return next(a for a in window().screen.areas if a.type == 'VIEW_3D')


def region(area, kind):
    return next(r for r in area.regions if r.type == kind)


def press(key, **where):
    window().event_simulate(type=key, value='PRESS', **where)
    window().event_simulate(type=key, value='RELEASE', **where)


def open_infer_tab():
    """Sidebar open, on the Infer tab: Ctrl+Wheel over the tab strip steps through the tabs
    (Item, Tool, View, then the add-ons' Infer). Blender 3.4 has no Python API for the active tab."""
    area = view3d()
    area.spaces[0].show_region_ui = True
    yield 0.5
    ui = region(area, 'UI')
    x, y = ui.x + ui.width - 8, ui.y + ui.height - 40
    for _ in range(3):
        window().event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        window().event_simulate(type='WHEELDOWNMOUSE', value='PRESS', x=x, y=y, ctrl=True)
        yield 0.3
    # The pointer parked in the view, so no button of the sidebar is drawn highlighted.
    main = region(area, 'WINDOW')
    window().event_simulate(type='MOUSEMOVE', value='NOTHING', x=main.x + 40, y=main.y + 40)


def scroll_sidebar(notches):
    """Scrolls the sidebar (positive: down) with the wheel over its panels' labels."""
    ui = region(view3d(), 'UI')
    x, y = ui.x + 20, ui.y + ui.height // 2
    window().event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
    for _ in range(abs(notches)):
        window().event_simulate(type='WHEELDOWNMOUSE' if notches > 0 else 'WHEELUPMOUSE', value='PRESS', x=x, y=y)
        yield 0.05
    main = region(view3d(), 'WINDOW')
    window().event_simulate(type='MOUSEMOVE', value='NOTHING', x=main.x + 40, y=main.y + 40)


def invoke(idname, **props):
    """Runs an operator as its panel button does, and waits until it has finished."""
    area = view3d()
    op = getattr(bpy.ops.infermod, idname)
    runs = sum(o.bl_idname == "INFERMOD_OT_" + idname for o in bpy.context.window_manager.operators)
    with bpy.context.temp_override(window=window(), area=area, region=region(area, 'WINDOW')):
        started = op('INVOKE_DEFAULT', **props)
    if started not in ({'RUNNING_MODAL'}, {'FINISHED'}):
        raise RuntimeError("infermod.%s did not start: %s" % (idname, started))
    waited = 0.0
    while sum(o.bl_idname == "INFERMOD_OT_" + idname for o in bpy.context.window_manager.operators) == runs:
        if waited > WAIT_LIMIT_S:
            raise RuntimeError("infermod.%s did not finish in %d s" % (idname, WAIT_LIMIT_S))
        waited += 0.5
        yield 0.5


def look_at(objects, rotation=(math.radians(58), 0.0, math.radians(35))):
    """The view turned to an oblique angle and framed on the objects."""
    area = view3d()
    r3d = area.spaces[0].region_3d
    r3d.view_perspective = 'PERSP'
    r3d.view_rotation = Euler(rotation).to_quaternion()
    for o in bpy.context.view_layer.objects:
        o.select_set(o in objects)
    with bpy.context.temp_override(window=window(), area=area, region=region(area, 'WINDOW')):
        bpy.ops.view3d.view_selected()


def select(objects, active):
    for o in bpy.context.view_layer.objects:
        o.select_set(o in objects)
    bpy.context.view_layer.objects.active = active


def color_by_template(objects):
    names = sorted({o.get("infer_template", "?") for o in objects})
    for o in objects:
        o.color = COLORS[names.index(o.get("infer_template", "?")) % len(COLORS)]
    shading = view3d().spaces[0].shading
    shading.type, shading.color_type = 'SOLID', 'OBJECT'


def screenshot(path):
    yield 1.0  # a few redraws: the status bar's report and the sidebar settle
    with bpy.context.temp_override(window=window(), area=view3d()):
        bpy.ops.screen.screenshot(filepath=path)


def reconstruct_story(cloud_path, template_dir, out_dir):
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    yield from invoke("import_cloud", filepath=cloud_path)
    cloud = bpy.context.view_layer.objects.active
    templates = template_collection(template_dir)
    templates.hide_viewport = True
    bpy.context.scene.infermod_reconstruct.templates = templates
    select([cloud], cloud)
    look_at([cloud])
    before = set(bpy.data.collections)
    yield from invoke("reconstruct", collection=templates.name)
    found = [o for c in bpy.data.collections if c not in before for o in c.objects]
    if not found:
        raise RuntimeError("Reconstruct found nothing")
    color_by_template(found)
    select([found[0]], found[0])
    yield from screenshot(os.path.join(out_dir, "ui_reconstruct.png"))
    print("infermod: Reconstruct: %d objects; ui_reconstruct.png" % len(found))
    return cloud, found


def pile_story(cloud, found, out_dir):
    cloud.hide_set(True)
    select(found, found[0])
    yield from invoke("pile")
    look_at(found, rotation=(math.radians(62), 0.0, math.radians(30)))
    select([found[0]], found[0])
    yield from scroll_sidebar(30)  # to Pile & Export, the last panel
    yield from screenshot(os.path.join(out_dir, "ui_pile.png"))
    print("infermod: Pile: %d objects; ui_pile.png" % len(found))


def generate_story(out_dir):
    window().scene = scene = bpy.data.scenes.new("Generate")
    yield 0.5  # the context follows the window to the new scene
    with bpy.data.libraries.load(BLOCK) as (src, dst):
        dst.objects = [n for n in src.objects if n in ("block", "block bezier")]
    for ob in dst.objects:
        scene.collection.objects.link(ob)
    yield 0.5  # the view layer lists the new objects
    template = next(o for o in dst.objects if o.type == 'MESH')
    curve = next(o for o in dst.objects if o.type == 'CURVE')
    select([template, curve], template)
    yield from invoke("generate", solid='FACES')
    made = bpy.context.view_layer.objects.active
    if made is None or made in (template, curve):
        raise RuntimeError("Generate made nothing")
    made.color = COLORS[1]
    template.color = COLORS[0]
    view3d().spaces[0].shading.color_type = 'OBJECT'
    look_at([made], rotation=(math.radians(55), 0.0, math.radians(20)))
    # The selection the Generate buttons act on: the template active, the curve selected.
    select([template, curve], template)
    yield from scroll_sidebar(-30)
    yield from scroll_sidebar(8)  # to the Generate panel
    yield from screenshot(os.path.join(out_dir, "ui_generate.png"))
    print("infermod: Generate: %s, %d faces; ui_generate.png" % (made.name, len(made.data.polygons)))


def stories(zip_path, cloud_path, template_dir, out_dir):
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="infermod")
    os.makedirs(out_dir, exist_ok=True)
    press('ESC')  # the splash screen
    yield from open_infer_tab()
    cloud, found = yield from reconstruct_story(cloud_path, template_dir, out_dir)
    yield from pile_story(cloud, found, out_dir)
    yield from generate_story(out_dir)


def main():
    steps = stories(*args())

    def tick():
        try:
            return next(steps)
        except StopIteration:
            bpy.ops.wm.quit_blender()
        except Exception:
            traceback.print_exc()
            print("infermod: screenshots failed")
            os._exit(1)
        return None

    bpy.app.timers.register(tick, first_interval=1.0)


main()
