"""Blender script behind the README's Reconstruct picture: install the built add-on, import the
example heap's scan with it, put the templates in a collection, run Infer > Reconstruct
(infermod.reconstruct, headless, so it runs to the end without a modal loop), color each found
object by its template, render, and save the .blend.

Run (scripts/example.sh does this with a sandboxed user folder):
    blender -b --factory-startup --python-exit-code 1 --python blend_examples/reconstruct_and_render.py -- \
        dist/infermod-0.1.0.zip CLOUD.ply TEMPLATE_DIR OUT.png OUT.blend
"""
import math
import os
import sys
import time

import bpy
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from render_common import install_addon, render, template_collection  # noqa: E402
from mathutils import Vector

COLORS = [(0.8, 0.35, 0.1, 1), (0.15, 0.45, 0.8, 1), (0.3, 0.7, 0.3, 1), (0.75, 0.7, 0.2, 1)]


def args():
    argv = sys.argv[sys.argv.index("--") + 1:]
    if len(argv) != 5:
        raise SystemExit("usage: ... -- ADDON.zip CLOUD TEMPLATE_DIR PNG BLEND")
    return [os.path.abspath(a) for a in argv]


def material(name, color):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    bsdf.inputs["Base Color"].default_value = color
    return mat


def stage(scene, objects):
    lo = Vector((min(o.matrix_world.translation.x for o in objects), min(o.matrix_world.translation.y for o in objects), 0))
    hi = Vector((max(o.matrix_world.translation.x for o in objects), max(o.matrix_world.translation.y for o in objects), 0))
    center, size = (lo + hi) / 2, max((hi - lo).length, 0.4)
    floor = bpy.data.meshes.new("floor")
    s = 2 * size
    floor.from_pydata([(center.x - s, center.y - s, 0), (center.x + s, center.y - s, 0), (center.x + s, center.y + s, 0),
                       (center.x - s, center.y + s, 0)], [], [(0, 1, 2, 3)])
    fo = bpy.data.objects.new("floor", floor)
    fo.data.materials.append(material("floor", (0.6, 0.6, 0.6, 1)))
    scene.collection.objects.link(fo)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    target = center + Vector((0, 0, sum(o.matrix_world.translation.z for o in objects) / len(objects)))
    cam.location = target + Vector((1.5 * size, -2.2 * size, 1.7 * size))
    cam.rotation_euler = (target - cam.location).to_track_quat('-Z', 'Y').to_euler()
    cam.data.angle = math.radians(45)
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", 'SUN'))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), 0, math.radians(30))
    scene.collection.objects.link(sun)


def main():
    zip_path, cloud_path, template_dir, png, blend = args()
    install_addon(zip_path)
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    scene = bpy.context.scene
    if bpy.ops.infermod.import_cloud(filepath=cloud_path) != {'FINISHED'}:
        raise SystemExit("infermod: import failed")
    cloud = bpy.context.view_layer.objects.active
    cloud.hide_render = True
    templates = template_collection(template_dir)
    bpy.context.view_layer.objects.active = cloud
    before = set(bpy.data.collections)
    t = time.perf_counter()
    if bpy.ops.infermod.reconstruct(collection=templates.name) != {'FINISHED'}:
        raise SystemExit("infermod: reconstruct failed")
    seconds = time.perf_counter() - t
    out = next(c for c in bpy.data.collections if c not in before)
    names = sorted({o.get("infer_template", "?") for o in out.objects})
    mats = {n: material(n, COLORS[i % len(COLORS)]) for i, n in enumerate(names)}
    for o in out.objects:
        o.data.materials.append(mats[o.get("infer_template", "?")])
        print("infermod: %-12s score %.3f at (%.3f, %.3f, %.3f)" % ((o.get("infer_template"), o.get("infer_score", 0.0))
                                                                   + tuple(o.matrix_world.translation)))
    print("infermod: Reconstruct found %d objects in %.1f s (collection %s)" % (len(out.objects), seconds, out.name))
    stage(scene, list(out.objects))
    render(scene, png, world=(0.25, 0.27, 0.3))
    print("infermod: rendered %s" % png)
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    print("infermod: saved %s" % blend)


main()
