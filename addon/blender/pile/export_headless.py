"""Headless export of a scene's objects with collision nodes (see pile/export.py for the naming).

    blender -b scene.blend --addons infermod --python <add-on>/blender/pile/export_headless.py -- out.glb [out.dae ...]

Each output's format follows its extension (.glb/.gltf, .dae, .usd/.usda/.usdc). The exit code
is non-zero when an export fails (run Blender with --python-exit-code 1).
"""
import sys

import bpy


def main(argv):
    outputs = argv[argv.index("--") + 1:] if "--" in argv else []
    if not outputs:
        raise SystemExit("export_headless.py: give output paths after --")
    for path in outputs:
        r = bpy.ops.infermod.export_physics(filepath=path)
        if r != {'FINISHED'}:
            raise SystemExit("export to %s failed" % path)
        print("infermod: wrote", path)


main(sys.argv)
