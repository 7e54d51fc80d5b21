"""What the example scripts share: installing the built add-on into Blender and rendering a
still with Cycles on the CPU."""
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
