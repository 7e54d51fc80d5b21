"""Blender script for Generate (issue 7): installs the built add-on, builds the example
templates of generate_templates.py (block, brick, pipe, block with a swappable peg and flat
patch, pallet board) as mesh objects with their annotations as vertex groups (infer_repeat,
infer_swap.<set>.<part>), adds three curves (a Hilbert curve of order 2, a 12-step turtle walk
and a hand-made Bezier curve with 90-degree bends), runs infermod.generate for every template
and curve, prints what it made, and saves per template OUT_DIR/generate_<name>.blend (with the
results, 8-35 MB) and OUT_DIR/generate_<name>_template.blend (only the annotated template and
the curves, compressed: the small files kept in blend_examples/generate/). With --render PNG
it also renders the block's results (Workbench) for the README.

Run:
    blender -b --factory-startup --python-exit-code 1 --python blend_examples/generate_examples.py -- \
        dist/infermod-0.1.0.zip OUT_DIR [--render PNG]
"""
import os
import sys
import time

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import generate_templates  # noqa: E402


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    render = None
    if "--render" in argv:
        i = argv.index("--render")
        render = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    if len(argv) != 2:
        raise SystemExit("usage: blender -b --python generate_examples.py -- ADDON.zip OUT_DIR [--render PNG]")
    return argv[0], argv[1], render


def render_scene(path, objects):
    """Workbench render of the given objects from above at an angle."""
    from mathutils import Vector
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.render.resolution_x, scene.render.resolution_y = 1280, 720
    scene.display.shading.light = 'STUDIO'
    scene.display.shading.color_type = 'OBJECT'
    bpy.context.view_layer.update()
    lo = Vector((1e9, 1e9, 1e9))
    hi = -lo
    for ob in objects:
        for c in ob.bound_box:
            w = ob.matrix_world @ Vector(c)
            lo = Vector(map(min, lo, w))
            hi = Vector(map(max, hi, w))
    center, size = (lo + hi) / 2, (hi - lo).length
    cam_data = bpy.data.cameras.new("render camera")
    cam = bpy.data.objects.new("render camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = center + Vector((0.0, -0.9, 1.25)) * size
    cam.rotation_euler = (center - cam.location).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = cam
    scene.render.filepath = os.path.abspath(path)
    bpy.ops.render.render(write_still=True)


def install_addon(zip_path):
    if bpy.app.version >= (4, 2, 0):
        bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
    else:
        bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
        addon_utils.enable("infermod", default_set=True, handle_error=None)
    if not hasattr(bpy.types, "INFERMOD_OT_generate"):
        raise SystemExit("infermod: the add-on did not register infermod.generate")


def template_object(name, v, f, ann, location):
    me = bpy.data.meshes.new(name)
    me.from_pydata(v.astype(float).tolist(), [], f.tolist())
    me.update()
    ob = bpy.data.objects.new(name, me)
    ob.location = location
    bpy.context.collection.objects.link(ob)
    if ann.get("repeat"):
        ob.vertex_groups.new(name="infer_repeat").add(list(ann["repeat"]), 1.0, 'REPLACE')
    for set_name, parts in ann.get("interchange", {}).items():
        for k, ids in enumerate(parts):
            ob.vertex_groups.new(name="infer_swap.%s.%d" % (set_name, k)).add(list(ids), 1.0, 'REPLACE')
    return ob


def bezier_with_bends(name, step):
    """A Bezier curve whose knots have vector handles: straight runs joined at 90 degrees."""
    pts = np.array([[0, 0, 0], [2, 0, 0], [2, 1.5, 0], [3.5, 1.5, 0], [3.5, 1.5, 1.5]]) * step
    cd = bpy.data.curves.new(name, type='CURVE')
    cd.dimensions = '3D'
    sp = cd.splines.new('BEZIER')
    sp.bezier_points.add(len(pts) - 1)
    for bp, p in zip(sp.bezier_points, pts):
        bp.co = p
        bp.handle_left_type = bp.handle_right_type = 'VECTOR'
    ob = bpy.data.objects.new(name, cd)
    bpy.context.collection.objects.link(ob)
    return ob


def select_only(active, *others):
    for o in bpy.context.scene.objects:
        o.select_set(False)
    for o in (active,) + others:
        o.select_set(True)
    bpy.context.view_layer.objects.active = active


def main():
    zip_path, out_dir, render = args()
    os.makedirs(out_dir, exist_ok=True)
    install_addon(os.path.abspath(zip_path))
    for name, make in generate_templates.TEMPLATES.items():
        for o in list(bpy.data.objects):  # one template per .blend
            bpy.data.objects.remove(o)
        v, f, ann = make()
        ob = template_object(name, v, f, ann, (0.0, -4.0, 0.0))
        ext = v.max(axis=0) - v.min(axis=0)
        step = 3.0 * float(max(ext[1], ext[2]))
        # Samples at most a quarter of the thinnest wall (0.2 for the pipe and the pallet board).
        fraction = min(1.0 / 50.0, 0.05 / float(np.linalg.norm(ext)))
        curves = []
        for kind, extra in (('HILBERT', {"order": 2}), ('TURTLE', {"steps": 12, "seed": 3})):
            select_only(ob)
            before = set(bpy.data.objects)
            bpy.ops.infermod.make_curve(kind=kind, step=step, **extra)
            curves += [o for o in bpy.data.objects if o not in before]
        curves.append(bezier_with_bends(name + " bezier", step))
        for i, cu in enumerate(curves):
            cu.location = (i * 16.0 * step / 3.0, 0.0, 0.0)
        small = os.path.join(out_dir, "generate_%s_template.blend" % name)
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(small), compress=True, copy=True)
        made = []
        for i, cu in enumerate(curves):
            select_only(ob, cu)
            t = time.perf_counter()
            before = set(bpy.data.objects)
            result = bpy.ops.infermod.generate(seed=1, sample_fraction=fraction)
            made += [o for o in bpy.data.objects if o not in before]
            print("%-14s %-22s %s in %.2f s" % (name, cu.name, result, time.perf_counter() - t))
        if render and name == "block":
            for k, o in enumerate(made):
                o.color = ((0.9, 0.55, 0.2, 1), (0.3, 0.6, 0.9, 1), (0.5, 0.8, 0.4, 1))[k % 3]
            render_scene(render, made)
        path = os.path.join(out_dir, "generate_%s.blend" % name)
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(path))
        print("saved", path)


if __name__ == "__main__":
    main()
