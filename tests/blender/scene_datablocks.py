"""What a Blender test adds to the file, so that it can take it all away again."""
import bpy


def datablocks():
    """The objects, meshes and collections there are now."""
    return set(bpy.data.objects), set(bpy.data.meshes), set(bpy.data.collections)


def remove_added(before):
    """Removes the objects, meshes and collections added since datablocks() gave before."""
    for ob in [o for o in bpy.data.objects if o not in before[0]]:
        bpy.data.objects.remove(ob)
    for me in [m for m in bpy.data.meshes if m not in before[1]]:
        bpy.data.meshes.remove(me)
    for c in [c for c in bpy.data.collections if c not in before[2]]:
        bpy.data.collections.remove(c)
