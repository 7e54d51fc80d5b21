"""The Blender side of Reconstruct that touches bpy.data: gather the cloud and the templates,
show a step-mode candidate, and write the found objects into a new collection.

Only build_output() and the candidate preview add anything to the scene; build_output() runs
once, after the native work has succeeded, and removes what it made if it fails midway.
"""
from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix, Vector
from mathutils.bvhtree import BVHTree

from .cloud_object import NORMAL_ATTRIBUTE, VIEWPOINT_PROPERTY
from .mesh_data import mesh_arrays, new_mesh
from .reconstruct_settings import UNITS_PROPERTY

COLLECTION_NAME = "Reconstruction"
CANDIDATE_NAME = "infermod candidate"
#: Custom properties on every output object.
PROP_TEMPLATE, PROP_SCORE = "infer_template", "infer_score"
PROP_FITTED, PROP_INFERRED, PROP_CONTRADICTED = "infer_patches_fitted", "infer_patches_inferred", "infer_patches_contradicted"
PROP_FOUND_BY = "infer_found_by"
#: Scores a user can read: the RMS distance of the points an object explains to its posed
#: surface, in scene units, and the share of its visible surface the scan supports.
PROP_FIT_RMS, PROP_SUPPORTED = "infer_fit_rms", "infer_supported_share"
#: Points fit_rms measures at most per object (evenly strided beyond that).
FIT_POINTS = 20000


@dataclass
class Inputs:
    """What the native call needs, gathered from bpy.data (numpy only, safe to hand to a thread)."""

    cloud_name: str
    positions: np.ndarray  #: (N, 3) float32, the cloud object's object space
    normals: object  #: (N, 3) float32 from the infer_normal attribute, or None (estimated)
    templates: list  #: [(object name, vertices, faces or None for a point cloud)] in each template object's object space
    template_meshes: dict  #: object name -> its mesh datablock name (for INSTANCE output)
    viewpoint: object = None  #: (x, y, z) sensor position in the cloud's object space, from VIEWPOINT_PROPERTY, or None
    units: dict = None  #: template object name -> its units ("auto", "mm", ... or a factor as text)


def gather(context, collection_name: str, units: str = "auto", use_vertices: bool = False) -> Inputs:
    """Reads the active point-cloud object and the template collection. Raises ValueError
    with a message for the user when either cannot be used. A mesh with faces is refused
    unless use_vertices (its vertices are then the cloud)."""
    ob = context.view_layer.objects.active
    if ob is None:
        raise ValueError("Reconstruct needs an active point-cloud object (import one with Import Point Cloud)")
    if ob.type != 'MESH':
        raise ValueError("the active object '%s' is a %s, not a point-cloud mesh" % (ob.name, ob.type.lower()))
    me = ob.data
    if len(me.polygons) and not use_vertices:
        raise ValueError("the active object '%s' is a mesh with faces, not a point cloud: make an imported "
                         "point cloud active, or turn on Use Mesh Vertices to treat its vertices as one"
                         % ob.name)
    n = len(me.vertices)
    if n == 0:
        raise ValueError("the point cloud '%s' has no points" % ob.name)
    positions = np.empty(n * 3, np.float32)
    me.vertices.foreach_get("co", positions)
    normals = None
    attr = me.attributes.get(NORMAL_ATTRIBUTE)
    if attr is not None and attr.domain == 'POINT' and attr.data_type == 'FLOAT_VECTOR':
        normals = np.empty(n * 3, np.float32)
        attr.data.foreach_get("vector", normals)
        normals = normals.reshape(-1, 3)
    if not collection_name:
        raise ValueError("choose a template collection (its mesh objects are the templates)")
    coll = bpy.data.collections.get(collection_name)
    if coll is None:
        raise ValueError("there is no collection named '%s'" % collection_name)
    templates, meshes, unit_of = [], {}, {}
    for t in sorted(coll.all_objects, key=lambda o: o.name):
        if t.type != 'MESH' or t == ob:
            continue
        v, f = mesh_arrays(t)
        templates.append((t.name, v, f if len(f) else None))  # no faces: a point-cloud template, meshed by the core
        meshes[t.name] = t.data.name
        unit_of[t.name] = str(t.get(UNITS_PROPERTY, units))
    if not templates:
        raise ValueError("the collection '%s' holds no mesh objects to use as templates" % collection_name)
    return Inputs(ob.name, positions.reshape(-1, 3), normals, templates, meshes, _viewpoint(ob), unit_of)


def _viewpoint(ob):
    """The cloud object's recorded sensor position (set on import from a PCD VIEWPOINT), or
    None; a property that is not three finite numbers is an error the user can fix."""
    v = ob.get(VIEWPOINT_PROPERTY)
    if v is None:
        return None
    try:
        xyz = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        xyz = ()
    if len(xyz) != 3 or not all(np.isfinite(xyz)):
        raise ValueError("the custom property %s of '%s' must be three numbers (the scanner position), got %r"
                         % (VIEWPOINT_PROPERTY, ob.name, v if not hasattr(v, "to_list") else v.to_list()))
    return xyz


def _matrix(m) -> Matrix:
    """A 4x4 numpy array as a Matrix (an RNA matrix property given nested lists reads them
    column by column, so rows must go through Matrix)."""
    return Matrix([[float(x) for x in row] for row in np.asarray(m, np.float64)])


class FitMeasure:
    """Fit RMS of found objects: the distance of each point an object explained to the nearest
    point of its template's surface at the object's pose (Blender's BVH tree, exact), in scene
    units. One tree per template, built on first use."""

    def __init__(self, inputs: Inputs):
        self._inputs = inputs
        self._trees = {}
        cloud_ob = bpy.data.objects[inputs.cloud_name]
        # object -> world scale of the cloud (uniform scale assumed, as poses are similarities)
        self._world_scale = float(abs(np.linalg.det(np.array(cloud_ob.matrix_world)[:3, :3])) ** (1.0 / 3.0))

    def _tree(self, template):
        if template not in self._trees:
            tree = None
            for name, v, f in self._inputs.templates:
                if name == template and f is not None and len(f):
                    tree = BVHTree.FromPolygons(np.asarray(v, np.float64).tolist(), np.asarray(f).tolist())
            self._trees[template] = tree
        return self._trees[template]

    def rms(self, obj):
        """The fit RMS of a core FoundObject in scene units, or None (no explained points, or a
        point-cloud template: no surface to measure against)."""
        idx = np.asarray(obj.removed_points)
        tree = self._tree(obj.template)
        if idx.size == 0 or tree is None:
            return None
        idx = idx[::max(1, -(-idx.size // FIT_POINTS))]
        pose = np.asarray(obj.pose, np.float64)
        inv = np.linalg.inv(pose)
        q = self._inputs.positions[idx].astype(np.float64) @ inv[:3, :3].T + inv[:3, 3]
        d2 = 0.0
        for p in q:
            hit = tree.find_nearest(Vector(p))[0]
            d2 += (hit - Vector(p)).length_squared
        # template units -> cloud units (the pose's scale) -> scene units
        return float(np.sqrt(d2 / len(q))) * float(obj.scale) * self._world_scale


def world_pose(cloud_ob, pose: np.ndarray) -> np.ndarray:
    """The object's world matrix: the cloud object's transform after the template -> cloud pose."""
    return np.array(cloud_ob.matrix_world, np.float64) @ np.asarray(pose, np.float64)


#: Step mode's candidate: a translucent solid in this color (RGBA); a wireframe of a dense
#: template read as a black blob.
CANDIDATE_COLOR = (1.0, 0.55, 0.1, 0.35)


def show_candidate(scene, inputs: Inputs, obj):
    """A temporary translucent object showing a step-mode candidate (the template's mesh at its
    pose, drawn in front), in the scene's master collection. Returns it; remove with
    remove_candidate. The template's mesh is copied, so its material goes on the copy only."""
    remove_candidate()
    cloud_ob = bpy.data.objects[inputs.cloud_name]
    me = bpy.data.meshes[inputs.template_meshes[obj.template]].copy()
    me.materials.clear()
    mat = bpy.data.materials.new(CANDIDATE_NAME)
    _candidates.append((bpy.data.meshes, me.name))
    _candidates.append((bpy.data.materials, mat.name))
    mat.diffuse_color = CANDIDATE_COLOR  # what Solid shading shows, alpha included
    mat.blend_method = 'BLEND'  # and what Material Preview shows
    mat.use_backface_culling = True
    me.materials.append(mat)
    cand = bpy.data.objects.new(CANDIDATE_NAME, me)
    _candidates.append((bpy.data.objects, cand.name))
    cand.matrix_world = _matrix(world_pose(cloud_ob, obj.pose))
    cand.display_type = 'SOLID'
    cand.color = CANDIDATE_COLOR  # for a viewport that colors by object
    cand.show_in_front = True
    cand.hide_select = True
    scene.collection.objects.link(cand)
    return cand


_candidates = []  # (bpy.data collection, name) of the preview datablocks show_candidate made and has not removed


def remove_candidate():
    """Removes the step-mode preview datablocks this module made (never a user's)."""
    while _candidates:
        where, name = _candidates.pop()
        block = where.get(name)
        if block is not None:
            where.remove(block)


def object_name(template: str, number: int) -> str:
    """ "CrackerBox 1": the template's name and the object's number among the results, counted
    from 1 (not "CrackerBox.00", which reads as one of Blender's duplicate suffixes)."""
    return "%s %d" % (template, number)


def build_output(context, inputs: Inputs, objects, output: str):
    """A new collection (COLLECTION_NAME, made unique by Blender) under the scene's with one
    mesh object per found object: origin at its pose, and either its solid (outputs "SOLID" and
    "FACES", the solid's vertices taken into the pose's local frame) or the template's own mesh data,
    shared (output "INSTANCE", and for an object whose solid could not be built). Returns
    (collection, [objects]); (None, []) when nothing was found, so no empty collection is left."""
    if not objects:
        return None, []
    cloud_ob = bpy.data.objects[inputs.cloud_name]
    fit = FitMeasure(inputs)
    made = []
    try:
        coll = bpy.data.collections.new(COLLECTION_NAME)
        made.append((bpy.data.collections, coll))
        out = []
        for i, obj in enumerate(objects):
            name = object_name(obj.template, i + 1)
            if output in ('SOLID', 'FACES') and obj.vertices is not None and len(obj.faces):
                inv = np.linalg.inv(np.asarray(obj.pose, np.float64))
                local = obj.vertices.astype(np.float64) @ inv[:3, :3].T + inv[:3, 3]
                me = new_mesh(name, local, obj.faces)
                made.append((bpy.data.meshes, me))
            else:
                me = bpy.data.meshes[inputs.template_meshes[obj.template]]
            ob = bpy.data.objects.new(name, me)
            made.append((bpy.data.objects, ob))
            ob.matrix_world = _matrix(world_pose(cloud_ob, obj.pose))
            ob[PROP_TEMPLATE] = obj.template
            ob[PROP_SCORE] = float(obj.score)
            ob[PROP_FITTED] = int(obj.patches_fitted)
            ob[PROP_INFERRED] = int(obj.patches_inferred)
            ob[PROP_CONTRADICTED] = int(obj.patches_contradicted)
            ob[PROP_FOUND_BY] = obj.found_by
            rms = fit.rms(obj)
            if rms is not None:
                ob[PROP_FIT_RMS] = rms
            ob[PROP_SUPPORTED] = float(obj.supported_share)
            coll.objects.link(ob)
            out.append(ob)
        context.scene.collection.children.link(coll)
    except Exception:
        for where, block in reversed(made):
            where.remove(block)
        raise
    return coll, out
