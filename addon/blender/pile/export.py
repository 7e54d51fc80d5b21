"""Engine-ready export: render meshes plus ``UCX_<name>_NN`` convex collision nodes.

Convention (Unreal Engine's, also understood by several Godot import scripts): each convex
collision piece is its own mesh node named ``UCX_<render node name>_NN`` (NN = 00, 01, ...),
parented to the render node so it moves with it. A DECOMPOSE object exports its CoACD pieces;
a CONVEX_HULL object exports one hull (made for the export and removed afterwards); a MESH
object exports no piece (an engine uses the render mesh as complex collision). Physics values
are custom properties and so land in glTF ``extras`` (``export_extras=True``):
``infermod_collision``, ``infermod_mass`` (kg), ``infermod_friction``, ``infermod_restitution``,
``infermod_density`` (kg/m^3). Formats: glTF 2.0 ``.glb`` always; COLLADA ``.dae`` where the
build has it (not Blender 5.0+); USD ``.usd/.usda/.usdc`` where the build has it (not Debian's 3.4).
"""
from __future__ import annotations

import os
from typing import List

import bmesh
import bpy

from . import logic, sim


def has_operator(module, name) -> bool:
    """True when bpy.ops.<module>.<name> exists in this build (hasattr is always True)."""
    try:
        getattr(getattr(bpy.ops, module), name).get_rna_type()
        return True
    except (AttributeError, KeyError):
        return False


def formats() -> List[str]:
    out = ["GLB"]
    if has_operator("wm", "collada_export"):
        out.append("DAE")
    if has_operator("wm", "usd_export"):
        out.append("USD")
    return out


def _hull_piece(ob):
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    bmesh.ops.convex_hull(bm, input=bm.verts, use_existing_faces=False)
    # convex_hull keeps the interior geometry; drop what is not on the hull
    interior = [v for v in bm.verts if not v.link_faces]
    bmesh.ops.delete(bm, geom=interior, context='VERTS')
    name = logic.collision_piece_name(ob.name, 0)
    me = bpy.data.meshes.new(name)
    bm.to_mesh(me)
    bm.free()
    piece = bpy.data.objects.new(name, me)
    for coll in ob.users_collection:
        coll.objects.link(piece)
    piece.parent = ob
    piece.matrix_parent_inverse.identity()
    piece.hide_render = True
    piece.display_type = 'WIRE'
    piece[sim.PROP_PIECE] = ob.name
    return piece


def export_scene(filepath: str, objects=None) -> List[str]:
    """Writes ``objects`` (default: every mesh in the scene that is not a collision piece) with
    their collision pieces. The format follows the extension (.glb/.gltf, .dae, .usd/.usda/.usdc).
    Returns the names of the nodes written. Raises ValueError for a format this build lacks."""
    ext = os.path.splitext(filepath)[1].lower()
    scene = bpy.context.scene
    if objects is None:
        objects = [o for o in scene.objects if o.type == 'MESH' and o.get(sim.PROP_PIECE) is None]
    temp = []
    try:
        nodes = []
        for ob in objects:
            pieces = sim.pieces_of(ob)
            if not pieces and ob.get(sim.PROP_SHAPE, 'CONVEX_HULL') == 'CONVEX_HULL':
                pieces = [_hull_piece(ob)]
                temp.extend(pieces)
            nodes.append(ob)
            nodes.extend(pieces)
        names = [o.name for o in nodes]
        with bpy.context.temp_override(selected_objects=nodes, active_object=nodes[0] if nodes else None):
            _write(filepath, ext)
        return names
    finally:
        for p in temp:
            me = p.data
            bpy.data.objects.remove(p)
            bpy.data.meshes.remove(me)


def _select_only(nodes):
    """Exporters read the view layer's selection, not the context override: select ``nodes``
    and return a function that puts the previous selection back."""
    vl = bpy.context.view_layer
    before = [o for o in vl.objects if o.select_get()]
    active = vl.objects.active
    for o in before:
        o.select_set(False)
    for o in nodes:
        o.select_set(True)

    def restore():
        for o in vl.objects:
            o.select_set(o in before)
        vl.objects.active = active
    return restore


def _write(filepath, ext):
    nodes = bpy.context.selected_objects
    restore = _select_only(nodes)
    try:
        if ext in (".glb", ".gltf"):
            r = bpy.ops.export_scene.gltf(filepath=filepath, export_format='GLB' if ext == ".glb" else 'GLTF_SEPARATE',
                                          use_selection=True, export_extras=True, export_apply=False)
        elif ext == ".dae":
            if not has_operator("wm", "collada_export"):
                raise ValueError("this Blender build has no COLLADA exporter (removed in 5.0)")
            r = bpy.ops.wm.collada_export(filepath=filepath, selected=True)
        elif ext in (".usd", ".usda", ".usdc"):
            if not has_operator("wm", "usd_export"):
                raise ValueError("this Blender build has no USD exporter (Debian's 3.4 is built without USD)")
            r = bpy.ops.wm.usd_export(filepath=filepath, selected_objects_only=True)
        else:
            raise ValueError("unknown export format %r: use .glb, .gltf, .dae or .usd" % ext)
        if r != {'FINISHED'}:
            raise RuntimeError("the exporter returned %s" % r)
    finally:
        restore()
