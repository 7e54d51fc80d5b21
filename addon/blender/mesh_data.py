"""Mesh data in and out of bpy as numpy arrays (float32 positions, int32 triangles: the formats
the core takes). Shared by every operator that hands a mesh to the core or makes one from its
result."""
import bpy
import numpy as np


def mesh_triangles(me):
    """(vertices (V, 3) float32, triangles (F, 3) int32) of a Mesh datablock, in its own space.
    Polygons are split by Blender's loop triangulation."""
    v = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", v)
    me.calc_loop_triangles()
    t = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", t)
    return v.reshape(-1, 3), t.reshape(-1, 3)


def mesh_arrays(ob):
    """mesh_triangles of a mesh object's data, in object space (its transform is not applied)."""
    return mesh_triangles(ob.data)


def new_mesh(name, vertices, faces):
    """A new Mesh datablock from (V, 3) vertices and (F, k) vertex indices per face. Removed
    again if it cannot be filled, so a failure adds nothing."""
    me = bpy.data.meshes.new(name)
    try:
        me.from_pydata(np.asarray(vertices, np.float64).tolist(), [], np.asarray(faces).tolist())
        me.update()
    except Exception:
        bpy.data.meshes.remove(me)
        raise
    return me
