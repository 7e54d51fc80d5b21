"""infermod.reconstruct inside Blender (issue 6): the synthetic scene of
tests/python/box_scene.py imported as a point cloud, its two box templates as mesh
objects in a collection, the operator run headless (execute), and its failure paths."""
import importlib
import json
import os
import sys
import time
import types

import bpy
import numpy as np
import pytest
from mathutils import Matrix

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
import box_scene as scene  # noqa: E402
from scene_datablocks import datablocks, remove_added  # noqa: E402

TEMPLATES = "infermod test templates"


@pytest.fixture(scope="module")
def cloud_path(tmp_path_factory):
    return scene.make_scene(str(tmp_path_factory.mktemp("reconstruct")))


def snapshot():
    """Everything a failed run must leave as it was."""
    return (sorted(o.name for o in bpy.data.objects), sorted(c.name for c in bpy.data.collections),
            sorted(m.name for m in bpy.data.meshes),
            {o.name: [list(r) for r in o.matrix_world] for o in bpy.data.objects})


def make_templates():
    """The two box templates, as mesh objects placed away from the scene (their object
    transforms must not matter: the mesh data in object space is the template)."""
    coll = bpy.data.collections.new(TEMPLATES)
    bpy.context.scene.collection.children.link(coll)
    for i, (name, size) in enumerate(scene.BOXES.items()):
        v, f = scene.box_mesh(size)
        me = bpy.data.meshes.new(name)
        me.from_pydata(v.tolist(), [], f.tolist())
        me.update()
        ob = bpy.data.objects.new(name, me)
        ob.location = (2.0 + i, 3.0, 1.0)
        ob.rotation_euler = (0.3, 0.0, 0.5)
        coll.objects.link(ob)
    bpy.context.view_layer.update()  # matrix_world from the location and rotation just set
    return coll


@pytest.fixture
def setup(addon, cloud_path):
    """The cloud (active) and the template collection; removes everything the test added."""
    before = datablocks()
    assert bpy.ops.infermod.import_cloud(filepath=cloud_path) == {'FINISHED'}
    cloud = bpy.context.view_layer.objects.active
    coll = make_templates()
    bpy.context.view_layer.objects.active = cloud
    yield cloud, coll
    remove_added(before)




def new_collections(before):
    return [c for c in bpy.data.collections if c.name not in before[1]]


def test_operator_is_registered(addon):
    rna = bpy.ops.infermod.reconstruct.get_rna_type()
    assert rna.identifier == "INFERMOD_OT_reconstruct"
    assert {"collection", "output", "step", "ring", "removal", "ground"} <= set(rna.properties.keys())
    assert hasattr(bpy.context.scene, "infermod_reconstruct")


def rna_summary(prop):
    """What must agree between two declarations of one option."""
    out = [prop.type, prop.name, prop.description]
    if prop.type == 'ENUM':
        out += [prop.default, [(i.identifier, i.name, i.description) for i in prop.enum_items]]
    else:
        out += [prop.default]
        if prop.type in ('INT', 'FLOAT'):
            out += [prop.hard_min, prop.hard_max]
    return out


def test_panel_settings_match_the_operator_options(addon):
    settings = importlib.import_module(addon[0] + ".blender.reconstruct_settings")
    op = bpy.ops.infermod.reconstruct.get_rna_type().properties
    panel = bpy.context.scene.infermod_reconstruct.bl_rna.properties
    assert set(settings.PANEL_OPTIONS) <= set(settings.OPTIONS) <= set(op.keys())
    for name in settings.PANEL_OPTIONS:
        assert rna_summary(panel[name]) == rna_summary(op[name]), name


def test_operator_defaults_are_the_cores(addon):
    core = importlib.import_module(addon[0] + ".core")
    settings = importlib.import_module(addon[0] + ".blender.reconstruct_settings")
    defaults = core.ReconstructOptions()
    op = bpy.ops.infermod.reconstruct.get_rna_type().properties
    for prop, key in settings.CORE_KEYS.items():
        assert op[prop].default == pytest.approx(defaults[key], rel=1e-6) if isinstance(defaults[key], float) \
            else op[prop].default == defaults[key], (prop, key)
    share = defaults["prepare.ground_min_fraction"]
    assert settings.GROUND_AUTO_SHARE == share
    auto = op["ground"].enum_items["auto"]
    assert "at least %d%% of the points" % round(100 * share) in auto.description


def test_reconstruct_solids_at_the_true_poses(addon, setup):
    cloud, coll = setup
    # a moved cloud object: the output must follow its transform
    cloud.location = (0.5, -0.25, 0.1)
    bpy.context.view_layer.update()
    before = snapshot()
    t0 = time.perf_counter()
    assert bpy.ops.infermod.reconstruct(collection=coll.name) == {'FINISHED'}
    print("\nReconstruct operator (SOLID) on %d points: %.2f s" % (len(cloud.data.vertices), time.perf_counter() - t0))
    made = new_collections(before)
    assert len(made) == 1 and made[0].name.startswith("Reconstruction")
    assert made[0].name in bpy.context.scene.collection.children
    obs = list(made[0].objects)
    assert len(obs) == len(scene.INSTANCES)
    # readable names: the template's and a number from 1, no Blender-like ".00" suffix
    assert sorted(int(o.name.rpartition(" ")[2]) for o in obs) == list(range(1, len(obs) + 1))
    assert all(o.name.rpartition(" ")[0] == o["infer_template"] for o in obs)
    offset = np.array(cloud.matrix_world)
    found = [(o["infer_template"], np.linalg.inv(offset) @ np.array(o.matrix_world)) for o in obs]
    for ti, fi, err, align in scene.match_found(found):
        assert fi is not None and err < 0.1 and align > 0.95, (ti, fi, err, align)
    for o in obs:
        assert 0.0 < o["infer_score"] <= 1.0 and o["infer_patches_fitted"] >= 3
        assert "infer_patches_inferred" in o and "infer_patches_contradicted" in o
        assert o["infer_found_by"] in ("patches", "point pairs")
        assert o.data.name not in before[2] and len(o.data.polygons) > 0
        # the solid in the pose's local frame: its vertices lie around the template's own box
        v = np.empty(len(o.data.vertices) * 3, np.float32)
        o.data.vertices.foreach_get("co", v)
        half = np.array(scene.BOXES[o["infer_template"]]) / 2
        assert np.linalg.norm(v.reshape(-1, 3).mean(axis=0)) < 0.1 * scene.diameter(o["infer_template"])
        assert (np.abs(v.reshape(-1, 3)).max(axis=0) < half * 1.3 + 0.01).all()
    # the scores a user reads: fit RMS against the exact distance to the box at the found pose
    result = importlib.import_module(addon[0] + ".blender.operators.reconstruct").last_result
    P = np.empty(len(cloud.data.vertices) * 3, np.float32)
    cloud.data.vertices.foreach_get("co", P)
    for i, found in enumerate(result.objects):
        o = next(o for o in obs if o.name == "%s %d" % (found.template, i + 1))
        q = P.reshape(-1, 3)[found.removed_points].astype(np.float64)
        inv = np.linalg.inv(np.asarray(found.pose, np.float64))
        q = np.abs(q @ inv[:3, :3].T + inv[:3, 3]) - np.array(scene.BOXES[found.template]) / 2
        d = np.where(q.max(axis=1) > 0, np.linalg.norm(np.maximum(q, 0), axis=1), -q.max(axis=1))
        assert o["infer_fit_rms"] == pytest.approx(found.scale * np.sqrt(np.mean(d ** 2)), rel=1e-3, abs=1e-7)
        assert o["infer_fit_rms"] < 0.01 * scene.diameter(found.template)
        assert 0.2 < o["infer_supported_share"] <= 1.0
    # the inputs are unchanged
    after = snapshot()
    for name in before[0]:
        assert after[3][name] == before[3][name]
    assert len(cloud.data.vertices) > 0 and set(o.name for o in coll.objects) == set(scene.BOXES)


def reconstruct_output(coll, output):
    """Runs Reconstruct with output; returns the scene before it and the new objects, one per box."""
    before = snapshot()
    assert bpy.ops.infermod.reconstruct(collection=coll.name, output=output) == {'FINISHED'}
    obs = list(new_collections(before)[0].objects)
    assert len(obs) == len(scene.INSTANCES)
    return before, obs


def test_instance_output_shares_the_template_mesh(addon, setup):
    cloud, coll = setup
    before, obs = reconstruct_output(coll, 'INSTANCE')
    for o in obs:
        assert o.data == bpy.data.objects[o["infer_template"]].data
    assert sorted(m.name for m in bpy.data.meshes) == before[2]  # no new mesh data
    found = [(o["infer_template"], np.array(o.matrix_world)) for o in obs]
    for ti, fi, err, align in scene.match_found(found):
        assert fi is not None and err < 0.1 and align > 0.95, (ti, fi, err, align)


def test_faces_output_is_a_closed_box_of_its_own_at_the_true_pose(addon, setup):
    cloud, coll = setup
    _, obs = reconstruct_output(coll, 'FACES')
    truth = scene.truth_poses()
    cloud_world = np.array(cloud.matrix_world)
    for ti, fi, err, align in scene.match_found([(o["infer_template"], np.array(o.matrix_world)) for o in obs]):
        assert fi is not None and err < 0.1 and align > 0.95, (ti, fi, err, align)
        o, (name, pose) = obs[fi], truth[ti]
        assert o.data != bpy.data.objects[name].data and len(o.data.polygons) == 12 and len(o.data.vertices) == 8
        # Its corners in the world are the true box's corners (the truth is in the cloud's frame).
        world = np.array(o.matrix_world)
        got = np.array([world[:3, :3] @ np.array(v.co) + world[:3, 3] for v in o.data.vertices])
        v, _ = scene.box_mesh(scene.BOXES[name])
        want = (cloud_world @ pose @ np.c_[v, np.ones(len(v))].T).T[:, :3]
        assert np.linalg.norm(got[:, None] - want[None], axis=2).min(axis=1).max() < 0.02 * scene.diameter(name)


def test_panel_settings_name_the_templates(addon, setup):
    cloud, coll = setup
    bpy.context.scene.infermod_reconstruct.templates = coll
    before = snapshot()
    try:
        assert bpy.ops.infermod.reconstruct(output='INSTANCE', max_objects=1) == {'FINISHED'}
    finally:
        bpy.context.scene.infermod_reconstruct.templates = None
    assert len(new_collections(before)[0].objects) == 1


def replace_template_meshes(coll, make):
    """Gives each template object of coll the mesh make(name, size) returns as (vertices, faces)."""
    for ob in coll.objects:
        v, f = make(ob.name, scene.BOXES[ob.name])
        me = bpy.data.meshes.new(ob.name + " as given")
        me.from_pydata(v.tolist(), [], f.tolist())
        me.update()
        ob.data = me


def test_templates_in_millimeters_and_as_points(addon, setup):
    cloud, coll = setup
    replace_template_meshes(coll, lambda name, size: (scene.box_mesh(size)[0] * 1000, scene.box_mesh(size)[1]))
    # The operator told "m", each template object's own property "mm": the objects win.
    for ob in coll.objects:
        ob["infermod_units"] = "mm"
    before = snapshot()
    assert bpy.ops.infermod.reconstruct(collection=coll.name, output='INSTANCE', units='m') == {'FINISHED'}
    obs = list(new_collections(before)[0].objects)
    assert len(obs) == len(scene.INSTANCES)
    for o in obs:  # the instance's transform carries the millimeters
        assert np.cbrt(np.linalg.det(np.array(o.matrix_world)[:3, :3])) == pytest.approx(0.001, rel=1e-5)
    found = [(o["infer_template"], np.array(o.matrix_world) @ np.diag([1000.0, 1000.0, 1000.0, 1.0])) for o in obs]
    for ti, fi, err, align in scene.match_found(found):
        assert fi is not None and err < 0.1 and align > 0.95, (ti, fi, err, align)
    # Without the property, Template Units "m" is taken at its word and refused with the sizes.
    for ob in coll.objects:
        del ob["infermod_units"]
    assert "with units m is" in failing(collection=coll.name, output='INSTANCE', units='m')
    # Templates given as points only (objects without faces), in meters: meshed by the core.
    replace_template_meshes(coll, lambda name, size: (scene.box_surface_points(size, 4000, 3), np.zeros((0, 3), np.int32)))
    bpy.context.view_layer.objects.active = cloud
    before = snapshot()
    assert bpy.ops.infermod.reconstruct(collection=coll.name, output='SOLID', max_objects=1) == {'FINISHED'}
    obs = list(new_collections(before)[0].objects)
    assert len(obs) == 1 and len(obs[0].data.polygons) > 0
    found = [(obs[0]["infer_template"], np.array(obs[0].matrix_world))]
    (fi, err, align), = [(f, e, a) for _, f, e, a in scene.match_found(found) if f is not None]
    assert err < 0.1 and align > 0.95


def failing(**kw):
    before = snapshot()
    with pytest.raises(RuntimeError) as e:  # an operator's ERROR report raises in bpy.ops
        bpy.ops.infermod.reconstruct(**kw)
    assert snapshot() == before
    return str(e.value)


def test_single_view_pcd_is_judged_from_its_viewpoint(addon, tmp_path):
    path = scene.make_scene(str(tmp_path), views=1, file_name="cloud.pcd")
    with open(path + ".json") as fh:
        recorded = json.load(fh)["viewpoints"][0]
    before = datablocks()
    try:
        assert bpy.ops.infermod.import_cloud(filepath=path) == {'FINISHED'}
        cloud = bpy.context.view_layer.objects.active
        assert list(cloud["infer_viewpoint"]) == pytest.approx(recorded, abs=1e-5)  # the PCD's VIEWPOINT
        coll = make_templates()
        bpy.context.view_layer.objects.active = cloud
        snap = snapshot()
        assert bpy.ops.infermod.reconstruct(collection=coll.name) == {'FINISHED'}
        made = new_collections(snap)
        assert len(made) == 1
        assert importlib.import_module(addon[0] + ".blender.operators.reconstruct").last_result.stats["viewpoint"]
        found = [(o["infer_template"], np.array(o.matrix_world)) for o in made[0].objects]
        assert found, "nothing found in the single view"
        matched = [fi for _, fi, err, _ in scene.match_found(found) if fi is not None and err < 0.1]
        assert len(matched) == len(found), "an object that matches no box"
        # a property that is not a position: the user is told, the scene stays as it was
        bpy.context.view_layer.objects.active = cloud
        cloud["infer_viewpoint"] = [1.0, 2.0]
        assert "must be three numbers" in failing(collection=coll.name)
    finally:
        remove_added(before)


def test_failures_leave_the_scene_unchanged(addon, setup):
    cloud, coll = setup
    bpy.context.view_layer.objects.active = None
    assert "needs an active point-cloud object" in failing(collection=coll.name)
    bpy.context.view_layer.objects.active = cloud
    assert "no collection named 'nope'" in failing(collection="nope")
    empty = bpy.data.collections.new("infermod empty templates")
    bpy.context.scene.collection.children.link(empty)
    assert "holds no mesh objects" in failing(collection=empty.name)
    assert "choose a template collection" in failing()
    # a cloud object without points
    me = bpy.data.meshes.new("infermod empty cloud")
    ob = bpy.data.objects.new("infermod empty cloud", me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    assert "has no points" in failing(collection=coll.name)
    # step mode needs a window
    bpy.context.view_layer.objects.active = cloud
    assert "Step Mode needs Blender's window" in failing(collection=coll.name, step=True)
    # a template no unit makes fit: the core's error, reported once
    big = bpy.data.objects[list(scene.BOXES)[0]]
    big.data.transform(Matrix.Scale(1e7, 4))
    assert "no common unit makes it fit" in failing(collection=coll.name)


def test_a_mesh_with_faces_is_refused_unless_its_vertices_are_asked_for(addon, setup, capfd):
    cloud, coll = setup
    cube = bpy.data.objects.new("infermod faced cloud", bpy.data.objects[list(scene.BOXES)[0]].data)
    bpy.context.scene.collection.objects.link(cube)
    bpy.context.view_layer.objects.active = cube
    message = failing(collection=coll.name)
    assert "is a mesh with faces, not a point cloud" in message and "Use Mesh Vertices" in message
    # asked for: its 8 corners are the cloud; nothing is found there, and no empty collection is left
    before = snapshot()
    capfd.readouterr()
    # (given tolerances skip the calibration scans, which only cost time here)
    assert bpy.ops.infermod.reconstruct(collection=coll.name, use_vertices=True, tol_root=0.1, tol_ring=0.1,
                                        sweep=False) == {'FINISHED'}
    assert snapshot() == before
    report = capfd.readouterr().out  # without a window Blender prints an operator's reports
    assert "Reconstruct: 0 objects, 8 points unexplained" in report and "tolerance floor" not in report


def test_step_mode_candidate_is_a_translucent_copy_and_leaves_nothing_behind(addon):
    """Step mode's candidate: the template's mesh drawn as a translucent solid in front of the
    cloud (a wireframe of a dense template was a black blob), at the candidate's pose; removing
    it takes away every datablock it made and leaves the template's mesh as it was."""
    rs = sys.modules[addon[0] + ".blender.reconstruct_data"]
    name = "candidate box"
    v, f = scene.box_mesh((0.2, 0.1, 0.05))
    template_mesh = bpy.data.meshes.new(name)
    template_mesh.from_pydata(v.tolist(), [], f.tolist())
    cloud = bpy.data.objects.new("candidate cloud", bpy.data.meshes.new("candidate cloud"))
    cloud.data.from_pydata([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)], [], [])
    cloud.location = (1.0, 2.0, 0.5)
    bpy.context.scene.collection.objects.link(cloud)
    bpy.context.view_layer.update()
    inputs = types.SimpleNamespace(cloud_name=cloud.name, template_meshes={name: template_mesh.name})
    pose = np.eye(4)
    pose[:3, 3] = (0.2, -0.1, 0.3)
    before = (set(bpy.data.objects), set(bpy.data.meshes), set(bpy.data.materials))
    cand = rs.show_candidate(bpy.context.scene, inputs, types.SimpleNamespace(template=name, pose=pose))
    assert cand.display_type == 'SOLID' and cand.show_in_front and cand.hide_select
    assert cand.data != template_mesh and len(cand.data.polygons) == len(template_mesh.polygons)
    assert 0.0 < cand.active_material.diffuse_color[3] < 1.0  # translucent in Solid shading
    assert len(template_mesh.materials) == 0  # the template is not touched
    expected = np.array(cloud.matrix_world) @ pose
    np.testing.assert_allclose(np.array(cand.matrix_world), expected, atol=1e-6)
    rs.remove_candidate()
    assert (set(bpy.data.objects), set(bpy.data.meshes), set(bpy.data.materials)) == before
    bpy.data.objects.remove(cloud)
    bpy.data.meshes.remove(bpy.data.meshes["candidate cloud"])
    bpy.data.meshes.remove(template_mesh)
