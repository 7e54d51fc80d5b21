"""Blender script for Generate (issue 7): installs the built add-on, builds the example
templates of generate_templates.py (block, brick, pipe, block with a swappable peg and flat
patch, pallet board) as mesh objects with their annotations as vertex groups (infer_repeat,
infer_swap.<set>.<part>), adds three curves (a Hilbert curve of order 2, a 12-step turtle walk
and a hand-made Bezier curve with 90-degree bends), runs infermod.generate for every template
and curve, prints what it made, and saves one .blend per template.

Run:
    blender -b --factory-startup --python-exit-code 1 --python blend_examples/generate_examples.py -- \
        dist/infermod-0.1.0.zip OUT_DIR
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
    if len(argv) != 2:
        raise SystemExit("usage: blender -b --python generate_examples.py -- ADDON.zip OUT_DIR")
    return argv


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
    zip_path, out_dir = args()
    os.makedirs(out_dir, exist_ok=True)
    install_addon(os.path.abspath(zip_path))
    for name, make in generate_templates.TEMPLATES.items():
        for o in list(bpy.data.objects):  # one template per .blend
            bpy.data.objects.remove(o)
        v, f, ann = make()
        ob = template_object(name, v, f, ann, (0.0, -4.0, 0.0))
        ext = v.max(axis=0) - v.min(axis=0)
        step = 3.0 * float(max(ext[1], ext[2]))
        curves = []
        for kind, extra in (('HILBERT', {"order": 2}), ('TURTLE', {"steps": 12, "seed": 3})):
            select_only(ob)
            before = set(bpy.data.objects)
            bpy.ops.infermod.make_curve(kind=kind, step=step, **extra)
            curves += [o for o in bpy.data.objects if o not in before]
        curves.append(bezier_with_bends(name + " bezier", step))
        for i, cu in enumerate(curves):
            cu.location = (i * 14.0 * step / 3.0, 0.0, 0.0)
            select_only(ob, cu)
            t = time.perf_counter()
            result = bpy.ops.infermod.generate(seed=1)
            print("%-14s %-22s %s in %.2f s" % (name, cu.name, result, time.perf_counter() - t))
        path = os.path.join(out_dir, "generate_%s.blend" % name)
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(path))
        print("saved", path)


if __name__ == "__main__":
    main()
