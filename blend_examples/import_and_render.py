"""Blender script behind the README's main job: install the built add-on, import a scan with
it, render the points colored by their estimated normal, and save the .blend.

Run (scripts/example.sh does this with a sandboxed user folder):
    blender -b --factory-startup --python-exit-code 1 --python blend_examples/import_and_render.py -- \
        dist/infermod-0.1.0.zip blend_examples/data/milk.pcd out.png out.blend
"""
import math
import os
import sys
import time

import bpy
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from render_common import install_addon, render  # noqa: E402
from mathutils import Matrix, Vector


def args():
    argv = sys.argv[sys.argv.index("--") + 1:]
    if len(argv) != 4:
        raise SystemExit("usage: ... -- ADDON.zip CLOUD PNG BLEND")
    return argv


def empty_scene():
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    return bpy.context.scene


def normal_material():
    """Emission colored by infer_normal mapped from [-1, 1] to [0, 1] (the usual normal map)."""
    mat = bpy.data.materials.new("normal colors")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "infer_normal"
    half = nt.nodes.new("ShaderNodeVectorMath")
    half.operation = 'MULTIPLY_ADD'
    half.inputs[1].default_value = (0.5, 0.5, 0.5)
    half.inputs[2].default_value = (0.5, 0.5, 0.5)
    emit = nt.nodes.new("ShaderNodeEmission")
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(attr.outputs["Vector"], half.inputs[0])
    nt.links.new(half.outputs["Vector"], emit.inputs["Color"])
    nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def set_display_material(ob, mat):
    """Points the add-on's Mesh to Points modifier at mat."""
    mod = ob.modifiers["Mesh to Points"]
    group = mod.node_group
    if hasattr(group, "interface"):
        ident = next(i.identifier for i in group.interface.items_tree
                     if getattr(i, "item_type", "") == 'SOCKET' and i.in_out == 'INPUT' and i.name == "Material")
    else:
        ident = group.inputs["Material"].identifier
    mod[ident] = mat


def camera_at_sensor(scene, points):
    """A camera at the scanner's position (the cloud frame's origin: x right, y down, z ahead)
    looking at the cloud's centroid, with a field of view that just holds every point."""
    center = Vector(points.mean(axis=0).tolist())
    ahead = center.normalized()
    up = Vector((0.0, -1.0, 0.0))
    z_cam = -ahead
    y_cam = (up - up.dot(z_cam) * z_cam).normalized()
    x_cam = y_cam.cross(z_cam)
    rot = Matrix((x_cam, y_cam, z_cam)).transposed()
    dirs = points / np.linalg.norm(points, axis=1, keepdims=True)
    half_angle = float(np.max(np.arccos(np.clip(dirs @ np.array(ahead), -1, 1))))
    cam_data = bpy.data.cameras.new("Scanner")
    cam_data.angle = min(2.4 * half_angle, math.radians(120))
    cam = bpy.data.objects.new("Scanner", cam_data)
    cam.matrix_world = Matrix.Translation((0, 0, 0)) @ rot.to_4x4()
    scene.collection.objects.link(cam)
    scene.camera = cam


def main():
    zip_path, cloud_path, png, blend = (os.path.abspath(a) for a in args())
    install_addon(zip_path)
    scene = empty_scene()
    t = time.perf_counter()
    result = bpy.ops.infermod.import_cloud(filepath=cloud_path, estimate_normals=True)
    if result != {'FINISHED'}:
        raise SystemExit("infermod: import failed: %s" % result)
    ob = bpy.context.view_layer.objects.active
    n = len(ob.data.vertices)
    pts = np.empty(n * 3, dtype=np.float32)
    ob.data.vertices.foreach_get("co", pts)
    pts = pts.reshape(-1, 3)
    normals = np.empty(n * 3, dtype=np.float32)
    ob.data.attributes["infer_normal"].data.foreach_get("vector", normals)
    normals = normals.reshape(-1, 3)
    facing = float(np.mean(np.einsum("ij,ij->i", normals, -pts) > 0))
    print("infermod: imported %d points in %.2f s; %.1f%% of normals face the scanner" % (n, time.perf_counter() - t, 100 * facing))
    set_display_material(ob, normal_material())
    camera_at_sensor(scene, pts)
    t = time.perf_counter()
    render(scene, png)
    print("infermod: rendered %s in %.2f s" % (png, time.perf_counter() - t))
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    print("infermod: saved %s" % blend)


main()
