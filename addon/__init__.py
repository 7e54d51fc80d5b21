"""infermod: infer complete objects from point clouds and template meshes, inside Blender.

The package has two halves (the glTF-Blender-IO split):

- ``core``: numpy in, numpy out, backed by the compiled module ``core/_infermod``. No bpy.
- ``blender``: operators, panels and scene building. Imported only by register(), so that
  ``import infermod.core`` works in plain Python (pytest, the CLI's helpers) without bpy.

Installed as a legacy add-on (Blender 3.4+) the package is ``infermod``; installed as a 4.2+
extension it is ``bl_ext.<repo>.infermod``. Every import here is relative for that reason.
"""

bl_info = {
    "name": "infermod",
    "author": "infermod developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Infer; Object > Infer; Add > Curve; File > Import / Export",
    "description": "Reconstruct template objects as closed solids in scanned point clouds, generate "
                   "meshes along curves, pile objects into settled rigid-body heaps and export them "
                   "with collision shapes",
    "category": "Import-Export",
}


def register():
    from . import blender

    blender.register()


def unregister():
    from . import blender

    blender.unregister()
