"""The template-analysis operator inside Blender (issue 3): overlays of the samples colored by
feature and occlusion weight, the cache, and failure without side effects."""
import bpy
import numpy as np
import pytest


def overlays(name):
    return {o.get("infermod_prior_overlay"): o for o in bpy.data.objects
            if str(o.get("infermod_prior_overlay", "")).startswith(name + "/")}


def weights(ob):
    attr = ob.data.attributes["infer_weight"]
    a = np.empty(len(attr.data), dtype=np.float32)
    attr.data.foreach_get("value", a)
    return a


def colors(ob):
    attr = ob.data.attributes["infer_color"]
    a = np.empty(len(attr.data) * 4, dtype=np.float32)
    attr.data.foreach_get("color", a)
    return a.reshape(-1, 4)


def positions(ob):
    a = np.empty(len(ob.data.vertices) * 3, dtype=np.float32)
    ob.data.vertices.foreach_get("co", a)
    return a.reshape(-1, 3)


def add_cube(name, size=2.0, location=(0.0, 0.0, 0.0)):
    bpy.ops.mesh.primitive_cube_add(size=size, location=location)
    ob = bpy.context.view_layer.objects.active
    ob.name = name
    return ob


def test_operator_is_registered(addon):
    rna = bpy.ops.infermod.analyze_template.get_rna_type()
    assert rna.identifier == "INFERMOD_OT_analyze_template"
    props = rna.properties
    assert props["alpha"].default == 95.0 and props["omega"].default == 5
    assert np.isclose(props["delta_fraction"].default, 0.05)


def test_cube_overlays_show_corner_features(addon, clean_scene):
    ob = add_cube("infermod test cube", location=(3.0, 0.0, 0.0))
    assert bpy.ops.infermod.analyze_template(samples=150, delta_fraction=0.15, use_cache=False) == {'FINISHED'}
    assert bpy.context.view_layer.objects.active == ob
    found = overlays(ob.name)
    assert set(found) == {ob.name + "/feature", ob.name + "/occlusion"}
    feat, occl = found[ob.name + "/feature"], found[ob.name + "/occlusion"]
    assert len(feat.data.vertices) == 150 and len(occl.data.vertices) == 150
    p = positions(feat)
    # World space: the cube of size 2 around (3, 0, 0); every sample on its surface.
    local = p - np.array([3.0, 0.0, 0.0], np.float32)
    assert np.abs(local).max() <= 1.0 + 1e-5
    assert np.isclose(np.abs(local).max(axis=1), 1.0, atol=1e-5).all()
    w = weights(feat)
    assert w.max() == pytest.approx(1.0)
    corner_distance = np.linalg.norm(np.abs(local) - 1.0, axis=1)
    assert corner_distance[np.argmax(w)] < 0.15 * np.sqrt(12)
    # Lighter is higher: the color is monotone in the weight.
    c = colors(feat)[:, 0]
    order = np.argsort(w)
    assert np.all(np.diff(c[order]) >= -1e-6)
    wo = weights(occl)
    assert (wo > 0).all() and (wo < 1).all()


def test_rerun_replaces_overlays_and_uses_the_cache(addon, clean_scene):
    ob = add_cube("infermod cached cube")
    for _ in range(2):
        bpy.context.view_layer.objects.active = ob
        assert bpy.ops.infermod.analyze_template(samples=60, delta_fraction=0.2) == {'FINISHED'}
    assert len(overlays(ob.name)) == 2


def test_mesh_without_faces_cancels_without_side_effects(addon, clean_scene):
    me = bpy.data.meshes.new("infermod no faces")
    me.vertices.add(3)
    ob = bpy.data.objects.new("infermod no faces", me)
    bpy.context.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    before = len(bpy.data.objects)
    # An ERROR report makes bpy.ops raise RuntimeError with the message (the operator CANCELLED).
    with pytest.raises(RuntimeError, match="no faces"):
        bpy.ops.infermod.analyze_template()
    assert len(bpy.data.objects) == before
    # Degenerate geometry (all faces of zero area) is the core's error, reported the same way.
    me2 = bpy.data.meshes.new("infermod flat")
    me2.from_pydata([(0, 0, 0), (1, 0, 0), (2, 0, 0)], [], [(0, 1, 2)])
    ob2 = bpy.data.objects.new("infermod flat", me2)
    bpy.context.collection.objects.link(ob2)
    bpy.context.view_layer.objects.active = ob2
    with pytest.raises(RuntimeError, match="zero surface area"):
        bpy.ops.infermod.analyze_template(use_cache=False)
    assert len(bpy.data.objects) == before + 1


def test_poll_needs_a_mesh(addon, clean_scene):
    bpy.ops.object.empty_add()
    with pytest.raises(RuntimeError):
        bpy.ops.infermod.analyze_template()
