"""What the example scripts share: installing the built add-on into Blender, the example
templates as a collection, and rendering a still with Cycles on the CPU."""
import os

import addon_utils
import bpy


def install_addon(zip_path):
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    addon_utils.enable("infermod", default_set=True, handle_error=None)
    if not hasattr(bpy.types, "INFERMOD_OT_import_cloud"):
        raise SystemExit("infermod: the add-on did not register its import operator")


def render(scene, png, world=(0.02, 0.02, 0.025), samples=16):
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False  # Debian's Cycles is built without OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = png
    if scene.world is None:
        scene.world = bpy.data.worlds.new("World")
    scene.world.color = world
    bpy.ops.render.render(write_still=True)


def read_obj(path):
    vertices, faces = [], []
    for line in open(path):
        p = line.split()
        if p and p[0] == "v":
            vertices.append(tuple(float(x) for x in p[1:4]))
        elif p and p[0] == "f":
            faces.append(tuple(int(x.split("/")[0]) - 1 for x in p[1:]))
    return vertices, faces


def template_collection(folder):
    """One mesh object per OBJ in folder, in a collection left out of the render."""
    coll = bpy.data.collections.new("Templates")
    bpy.context.scene.collection.children.link(coll)
    for i, name in enumerate(sorted(f for f in os.listdir(folder) if f.endswith(".obj"))):
        me = bpy.data.meshes.new(name[:-4])
        vertices, faces = read_obj(os.path.join(folder, name))
        me.from_pydata(vertices, [], faces)
        me.update()
        ob = bpy.data.objects.new(name[:-4], me)
        ob.location = (1.0 + 0.4 * i, 1.0, 0.0)
        coll.objects.link(ob)
    coll.hide_render = True
    return coll
