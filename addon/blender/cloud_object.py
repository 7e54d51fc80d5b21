"""Puts a point cloud into the scene: a mesh of loose vertices plus a Geometry Nodes display.

Why a mesh and not bpy.data.pointclouds: Python cannot add points to a PointCloud datablock
(no ``points.add``), while a mesh takes 1M vertices through ``foreach_set`` in milliseconds.
The per-point data lives in generic attributes, ``infer_normal`` (FLOAT_VECTOR) and
``infer_color`` (FLOAT_COLOR, linear RGBA); ``normal`` is a reserved name on meshes.
A "Mesh to Points" node group shows the vertices as points (Cycles and Workbench render them)
and a Set Material node gives them a material that reads ``infer_color``.

Works with Blender 3.4 (``NodeTree.inputs.new``) and 4.x (``NodeTree.interface.new_socket``).
"""
from __future__ import annotations

from typing import Optional

import bpy
import numpy as np

NORMAL_ATTRIBUTE = "infer_normal"
COLOR_ATTRIBUTE = "infer_color"
VIEWPOINT_PROPERTY = "infer_viewpoint"  #: object custom property: the sensor position of a single-view cloud
NODE_GROUP_NAME = "infermod Mesh to Points"
MODIFIER_NAME = "Mesh to Points"
COLOR_MATERIAL_NAME = "infermod Point Color"
PLAIN_MATERIAL_NAME = "infermod Point"
#: Bumped when the node group's layout changes, so an old group in a .blend is not reused.
_NODE_GROUP_TAG = ("infermod_node_group", 1)


def create_cloud_object(context, name: str, positions: np.ndarray, normals: Optional[np.ndarray],
                        colors: Optional[np.ndarray], radius: float, viewpoint=None):
    """Links a new object named ``name`` into the active collection and makes it active.

    positions/normals/colors: (N, 3) float32 (normals and colors may be None); radius: the
    display radius of each point in scene units; viewpoint: the sensor position (x, y, z) in
    the same coordinates, kept as the custom property VIEWPOINT_PROPERTY (Reconstruct reads
    it). Returns the object. If anything fails midway, the datablocks made so far are removed
    again before the exception propagates."""
    n = int(positions.shape[0])
    made = []
    try:
        me = bpy.data.meshes.new(name)
        made.append((bpy.data.meshes, me))
        me.vertices.add(n)
        _set_positions(me, positions)
        if normals is not None:
            attr = me.attributes.new(name=NORMAL_ATTRIBUTE, type='FLOAT_VECTOR', domain='POINT')
            attr.data.foreach_set("vector", _flat32(normals))
        if colors is not None:
            rgba = np.ones((n, 4), dtype=np.float32)
            rgba[:, :3] = colors
            attr = me.attributes.new(name=COLOR_ATTRIBUTE, type='FLOAT_COLOR', domain='POINT')
            attr.data.foreach_set("color", rgba.ravel())
        me.update()

        mat = _color_material() if colors is not None else _plain_material()
        me.materials.append(mat)

        ob = bpy.data.objects.new(name, me)
        made.append((bpy.data.objects, ob))
        if viewpoint is not None:
            ob[VIEWPOINT_PROPERTY] = [float(x) for x in viewpoint]
        mod = ob.modifiers.new(MODIFIER_NAME, 'NODES')
        group = _mesh_to_points_group()
        mod.node_group = group
        _set_modifier_input(mod, group, "Radius", float(radius))
        _set_modifier_input(mod, group, "Material", mat)

        (context.collection or context.scene.collection).objects.link(ob)
    except Exception:
        for collection, block in reversed(made):
            collection.remove(block)
        raise
    for other in context.view_layer.objects.selected:
        other.select_set(False)
    ob.select_set(True)
    context.view_layer.objects.active = ob
    return ob


def _set_positions(me, positions: np.ndarray) -> None:
    position = me.attributes.get("position")
    if position is not None:  # 3.5+: positions are a generic attribute, and this is fast
        # (in 4.5, vertices.foreach_set("co") takes 0.6 s for 1M points, this 2 ms)
        position.data.foreach_set("vector", _flat32(positions))
    else:  # 3.4
        me.vertices.foreach_set("co", _flat32(positions))


def _flat32(a: np.ndarray) -> np.ndarray:
    # foreach_set is ~10x slower on float64 (per-item conversion): always hand it float32.
    return np.ascontiguousarray(a, dtype=np.float32).ravel()


# --- node group ------------------------------------------------------------------------------

def _new_socket(group, name: str, in_out: str, socket_type: str):
    """A group input or output socket, in both node-group interface APIs."""
    if hasattr(group, "interface"):  # Blender 4.0+
        return group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
    sockets = group.inputs if in_out == 'INPUT' else group.outputs  # Blender 3.x
    return sockets.new(socket_type, name)


def _group_inputs(group):
    """{name: interface socket} of the group's inputs, in both APIs."""
    if hasattr(group, "interface"):
        return {item.name: item for item in group.interface.items_tree
                if getattr(item, "item_type", "") == 'SOCKET' and item.in_out == 'INPUT'}
    return {s.name: s for s in group.inputs}


def _set_modifier_input(mod, group, name: str, value) -> None:
    mod[_group_inputs(group)[name].identifier] = value


def _mesh_to_points_group():
    """The shared node group Geometry -> Mesh to Points(Radius) -> Set Material -> Geometry."""
    key, version = _NODE_GROUP_TAG
    for ng in bpy.data.node_groups:
        if ng.bl_idname == 'GeometryNodeTree' and ng.get(key) == version:
            return ng
    ng = bpy.data.node_groups.new(NODE_GROUP_NAME, 'GeometryNodeTree')
    ng[key] = version
    if hasattr(ng, "is_modifier"):  # 4.0+: show it in the modifier's node group menu
        ng.is_modifier = True
    _new_socket(ng, "Geometry", 'INPUT', 'NodeSocketGeometry')
    radius = _new_socket(ng, "Radius", 'INPUT', 'NodeSocketFloat')
    radius.default_value = 0.01
    radius.min_value = 0.0
    _new_socket(ng, "Material", 'INPUT', 'NodeSocketMaterial')
    _new_socket(ng, "Geometry", 'OUTPUT', 'NodeSocketGeometry')

    nodes, links = ng.nodes, ng.links
    gin = nodes.new('NodeGroupInput')
    gin.location = (-400, 0)
    m2p = nodes.new('GeometryNodeMeshToPoints')
    m2p.mode = 'VERTICES'
    m2p.location = (-150, 0)
    setmat = nodes.new('GeometryNodeSetMaterial')
    setmat.location = (100, 0)
    gout = nodes.new('NodeGroupOutput')
    gout.location = (350, 0)
    links.new(gin.outputs["Geometry"], m2p.inputs["Mesh"])
    links.new(gin.outputs["Radius"], m2p.inputs["Radius"])
    links.new(m2p.outputs["Points"], setmat.inputs["Geometry"])
    links.new(gin.outputs["Material"], setmat.inputs["Material"])
    links.new(setmat.outputs["Geometry"], gout.inputs["Geometry"])
    return ng


# --- materials -------------------------------------------------------------------------------

def _color_material():
    """Principled BSDF whose base color is the ``infer_color`` point attribute (Cycles)."""
    mat = bpy.data.materials.get(COLOR_MATERIAL_NAME)
    if mat is not None:
        return mat
    mat = bpy.data.materials.new(COLOR_MATERIAL_NAME)
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    bsdf = next(nd for nd in nodes if nd.type == 'BSDF_PRINCIPLED')
    attr = nodes.new('ShaderNodeAttribute')
    attr.attribute_name = COLOR_ATTRIBUTE
    attr.location = (bsdf.location.x - 300, bsdf.location.y)
    mat.node_tree.links.new(attr.outputs["Color"], bsdf.inputs["Base Color"])
    mat.diffuse_color = (0.8, 0.8, 0.8, 1.0)  # Workbench (Material color) and the viewport
    return mat


def _plain_material():
    mat = bpy.data.materials.get(PLAIN_MATERIAL_NAME)
    if mat is None:
        mat = bpy.data.materials.new(PLAIN_MATERIAL_NAME)
        mat.diffuse_color = (0.6, 0.6, 0.6, 1.0)
    return mat
