"""Generate inside Blender (issue 7): annotate, make_curve, generate; the template and the curve
stay untouched, failures report and change nothing."""
import re

import bpy
import numpy as np
import pytest


def lattice_block(name):
    """The 2 x 1 x 1 test block with a lattice of 8 x 4 x 4 cells on its faces, as a mesh object."""
    n, size = (8, 4, 4), (2.0, 1.0, 1.0)
    ids, verts, faces = {}, [], []

    def vid(c):
        if c not in ids:
            ids[c] = len(verts)
            verts.append(tuple(size[k] * c[k] / n[k] for k in range(3)))
        return ids[c]

    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            for i in range(n[a]):
                for j in range(n[b]):
                    def corner(di, dj):
                        c = [0, 0, 0]
                        c[axis] = n[axis] if side else 0
                        c[a], c[b] = i + di, j + dj
                        return vid(tuple(c))
                    v00, v10, v11, v01 = corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)
                    faces.append((v00, v10, v11, v01) if side else (v00, v01, v11, v10))
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.update()
    ob = bpy.data.objects.new(name, me)
    bpy.context.collection.objects.link(ob)
    return ob


def positions(ob):
    a = np.empty(len(ob.data.vertices) * 3, dtype=np.float32)
    ob.data.vertices.foreach_get("co", a)
    return a.reshape(-1, 3)


def activate(ob, *selected):
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    for o in (ob,) + selected:
        o.select_set(True)
    bpy.context.view_layer.objects.active = ob


def select_vertices(ob, mask):
    """Selects exactly the vertices in mask (edges and faces cleared so nothing else flushes in)."""
    me = ob.data
    me.polygons.foreach_set("select", np.zeros(len(me.polygons), dtype=bool))
    me.edges.foreach_set("select", np.zeros(len(me.edges), dtype=bool))
    me.vertices.foreach_set("select", np.asarray(mask, dtype=bool))


def annotate_repeat(ob):
    """Selects the vertices with 0.5 <= x <= 1.5 and runs infermod.annotate in Edit Mode."""
    activate(ob)
    p = positions(ob)
    sel = (p[:, 0] >= 0.5 - 1e-5) & (p[:, 0] <= 1.5 + 1e-5)
    select_vertices(ob, sel)
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        assert bpy.ops.infermod.annotate(kind='REPEAT') == {'FINISHED'}
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    return np.flatnonzero(sel)


def poly_curve(name, points):
    data = bpy.data.curves.new(name, type='CURVE')
    data.dimensions = '3D'
    sp = data.splines.new('POLY')
    sp.points.add(len(points) - 1)
    sp.points.foreach_set("co", np.hstack([np.asarray(points, np.float32), np.ones((len(points), 1), np.float32)]).ravel())
    ob = bpy.data.objects.new(name, data)
    bpy.context.collection.objects.link(ob)
    return ob


def curve_points(ob):
    sp = ob.data.splines[0]
    a = np.empty(len(sp.points) * 4, dtype=np.float32)
    sp.points.foreach_get("co", a)
    return a.reshape(-1, 4)[:, :3]


def edge_uses(ob):
    me = ob.data
    me.calc_loop_triangles()
    t = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
    me.loop_triangles.foreach_get("vertices", t)
    t = t.reshape(-1, 3)
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)[1]


def test_operators_are_registered(addon):
    for name in ("annotate", "make_curve", "generate"):
        rna = getattr(bpy.ops.infermod, name).get_rna_type()
        assert rna.identifier == "INFERMOD_OT_" + name
    assert 'UNDO' in bpy.types.INFERMOD_OT_generate.bl_options
    assert hasattr(bpy.types, "INFERMOD_PT_generate")


def test_annotate_puts_the_selection_into_the_vertex_group(addon, clean_scene):
    ob = lattice_block("gen block annotate")
    ids = annotate_repeat(ob)
    group = ob.vertex_groups["infer_repeat"]
    members = sorted(v.index for v in ob.data.vertices if any(g.group == group.index for g in v.groups))
    assert members == ids.tolist()
    # An interchange part goes to infer_swap.<set>.<part>.
    activate(ob)
    p = positions(ob)
    select_vertices(ob, p[:, 2] > 1 - 1e-5)
    bpy.ops.object.mode_set(mode='EDIT')
    try:
        assert bpy.ops.infermod.annotate(kind='SWAP', set_name="top", part=1) == {'FINISHED'}
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
    assert "infer_swap.top.1" in ob.vertex_groups


def test_make_curve_hilbert_matches_the_core(addon, addon_core, clean_scene):
    bpy.context.scene.cursor.location = (0.0, 0.0, 0.0)
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = None
    before = set(bpy.data.objects)
    assert bpy.ops.infermod.make_curve(kind='HILBERT', order=2, step=2.5) == {'FINISHED'}
    made = [o for o in bpy.data.objects if o not in before]
    assert len(made) == 1 and made[0].type == 'CURVE'
    assert np.allclose(curve_points(made[0]), addon_core.hilbert_curve(2, 2.5), atol=1e-5)
    assert bpy.ops.infermod.make_curve(kind='TURTLE', steps=12, step=3.0, seed=4) == {'FINISHED'}
    assert bpy.ops.infermod.make_curve(kind='RANDOM', vertices=5, step=3.0, seed=4) == {'FINISHED'}


def test_generate_makes_a_closed_mesh_and_leaves_inputs_untouched(addon, clean_scene):
    ob = lattice_block("gen block")
    annotate_repeat(ob)
    curve = poly_curve("gen L curve", [(0, 0, 0), (6, 0, 0), (6, 6, 0)])
    curve.location = (10.0, 0.0, 0.0)
    before_vertices = positions(ob).copy()
    before_curve = curve_points(curve).copy()
    before = set(bpy.data.objects)
    activate(ob, curve)
    assert bpy.ops.infermod.generate(sample_fraction=0.03, node_fraction=0.1) == {'FINISHED'}
    made = [o for o in bpy.data.objects if o not in before]
    assert len(made) == 1 and made[0].type == 'MESH'
    out = made[0]
    assert (edge_uses(out) == 2).all()  # closed, manifold
    p = positions(out)
    # World space: the curve object sits at x = 10; the L spans [10, 16.5] x [-0.5, 6].
    assert p[:, 0].min() == pytest.approx(10.0, abs=0.15) and p[:, 0].max() == pytest.approx(16.5, abs=0.15)
    assert p[:, 1].max() == pytest.approx(6.0, abs=0.15)
    assert np.array_equal(positions(ob), before_vertices)
    assert np.array_equal(curve_points(curve), before_curve)
    assert out.get("infermod_generated", "").startswith("gen block/gen L curve/")


def test_generate_failure_reports_and_changes_nothing(addon, clean_scene):
    ob = lattice_block("gen block short")
    annotate_repeat(ob)
    curve = poly_curve("gen short curve", [(0, 0, 0), (1, 0, 0)])
    before = set(bpy.data.objects)
    activate(ob, curve)
    with pytest.raises(RuntimeError, match="shorter than one template"):
        bpy.ops.infermod.generate()
    assert set(bpy.data.objects) == before
    tight = poly_curve("gen tight curve", [(0, 0, 0), (4, 0, 0), (4, 0.5, 0), (8, 0.5, 0)])
    activate(ob, tight)
    # The poly curve's second piece (control points 2 and 3, 0.5 long) is the tight run.
    with pytest.raises(RuntimeError, match="bends too tightly.*between control points 2 and 3 of 'gen tight curve'"):
        bpy.ops.infermod.generate()
    assert set(bpy.data.objects) == before | {tight}


def test_generate_along_a_bezier_with_right_angles(addon, clean_scene):
    """A hand-made Bezier curve with vector handles (straight runs, 90-degree bends), evaluated at
    its resolution: one closed mesh following it."""
    ob = lattice_block("gen block bezier")
    annotate_repeat(ob)
    cd = bpy.data.curves.new("gen bezier", type='CURVE')
    cd.dimensions = '3D'
    sp = cd.splines.new('BEZIER')
    corners = [(0, 0, 0), (6, 0, 0), (6, 4.5, 0), (10.5, 4.5, 0), (10.5, 4.5, 4.5)]
    sp.bezier_points.add(len(corners) - 1)
    for bp, p in zip(sp.bezier_points, corners):
        bp.co = p
        bp.handle_left_type = bp.handle_right_type = 'VECTOR'
    cu = bpy.data.objects.new("gen bezier", cd)
    bpy.context.collection.objects.link(cu)
    before = set(bpy.data.objects)
    activate(ob, cu)
    assert bpy.ops.infermod.generate(sample_fraction=0.03) == {'FINISHED'}
    out = [o for o in bpy.data.objects if o not in before][0]
    assert (edge_uses(out) == 2).all()
    p = positions(out)
    assert p[:, 2].max() == pytest.approx(4.5, abs=0.15)  # climbs the last, vertical run
    assert p[:, 0].max() == pytest.approx(11.0, abs=0.15)


def test_generate_errors_name_the_users_control_points(addon, clean_scene):
    """Blender's default Bezier (two control points, an S-bend evaluated into 12 samples per
    piece) bends too tightly for the 1 x 1 block: the error names control points 1 and 2 and the
    curve, never the internal samples (it said "from point 1 to point 2")."""
    ob = lattice_block("gen block default bezier")
    annotate_repeat(ob)
    bpy.ops.curve.primitive_bezier_curve_add()
    cu = bpy.context.view_layer.objects.active
    before = set(bpy.data.objects)
    activate(ob, cu)
    with pytest.raises(RuntimeError) as info:
        bpy.ops.infermod.generate()
    text = str(info.value)
    assert "bends too tightly" in text
    assert "the straight run between control points 1 and 2 of '%s'" % cu.name in text
    assert not re.search(r"\bpoints? \d+ to point \d+", text)
    assert set(bpy.data.objects) == before


def test_generate_faces_solid_is_the_mitered_l_selected_and_active(addon, clean_scene):
    """solid='FACES' carries the template's faces: along (0,0,0) -> (6,0,0) -> (6,6,0) every
    vertex lies on the surface of the L [0, 6.5] x [-0.5, 0.5] u [5.5, 6.5] x [-0.5, 6] (z in
    [-0.5, 0.5]; the miter keeps the outer corner square), the mesh is closed, it has far fewer
    faces than the samples solid, and it is the selected, active object."""
    ob = lattice_block("gen block faces")
    annotate_repeat(ob)
    curve = poly_curve("gen L faces", [(0, 0, 0), (6, 0, 0), (6, 6, 0)])
    before = set(bpy.data.objects)
    activate(ob, curve)
    assert bpy.ops.infermod.generate(solid='FACES') == {'FINISHED'}
    out = [o for o in bpy.data.objects if o not in before][0]
    assert bpy.context.view_layer.objects.active is out and out.select_get()
    assert not ob.select_get() and not curve.select_get()
    assert (edge_uses(out) == 2).all()
    p = positions(out).astype(float)

    def box_sdf(lo, hi):
        q = np.maximum(lo - p, p - hi)
        return np.where((q > 0).any(axis=1), np.linalg.norm(np.maximum(q, 0), axis=1), q.max(axis=1))

    sdf = np.minimum(box_sdf(np.array([0, -0.5, -0.5]), np.array([6.5, 0.5, 0.5])),
                     box_sdf(np.array([5.5, -0.5, -0.5]), np.array([6.5, 6.0, 0.5])))
    assert np.abs(sdf).max() < 1e-4
    assert len(out.data.polygons) < 3 * (2 * 96 + 11 * 128)  # the template tiled: head, tail, 11 slabs


def sketch(name, points):
    """A Grease Pencil object with one stroke through points (frame 1), in either Blender's API."""
    if hasattr(bpy.data, "grease_pencils_v3"):  # Blender 4.3+
        gp = bpy.data.grease_pencils_v3.new(name)
        frame = gp.layers.new("sketch").frames.new(1)
        if len(points):
            frame.drawing.add_strokes([len(points)])
            for p, q in zip(frame.drawing.strokes[0].points, points):
                p.position = tuple(q)
    else:
        gp = bpy.data.grease_pencils.new(name)
        frame = gp.layers.new("sketch").frames.new(1)
        if len(points):
            stroke = frame.strokes.new()
            stroke.points.add(len(points))
            for p, q in zip(stroke.points, points):
                p.co = tuple(q)
    ob = bpy.data.objects.new(name, gp)
    bpy.context.collection.objects.link(ob)
    return ob


def test_generate_follows_a_grease_pencil_sketch(addon, clean_scene):
    """A hand-drawn L (a point every 5 cm with a 3 cm tremor) as a Grease Pencil stroke: the block
    follows it as it follows the poly L, a closed mesh within the block's half-size of the L."""
    ob = lattice_block("gen block sketch")
    annotate_repeat(ob)
    rng = np.random.default_rng(2)
    run = np.linspace(0.0, 8.0, 161)
    corners = np.concatenate([np.stack([run, 0 * run, 0 * run], axis=1),
                              np.stack([0 * run[1:] + 8.0, run[1:], 0 * run[1:]], axis=1)])
    drawn = corners + rng.normal(scale=0.03, size=corners.shape) * [1, 1, 0]
    gp = sketch("gen sketch", drawn)
    gp.location = (0.0, 20.0, 0.0)
    before = set(bpy.data.objects)
    activate(ob, gp)
    assert bpy.ops.infermod.generate(sample_fraction=0.03) == {'FINISHED'}
    out = [o for o in bpy.data.objects if o not in before][0]
    assert (edge_uses(out) == 2).all()
    p = positions(out).astype(float) - [0.0, 20.0, 0.0]
    assert p[:, 0].min() == pytest.approx(0.0, abs=0.25) and p[:, 0].max() == pytest.approx(8.5, abs=0.25)
    assert p[:, 1].max() == pytest.approx(8.0, abs=0.25) and p[:, 2].max() == pytest.approx(0.5, abs=0.1)
    # Distance of every vertex to the L's two runs: within the block's half-diagonal section.
    to_first = np.hypot(np.maximum(np.abs(p[:, 0] - 4.0) - 4.0, 0.0), p[:, 1])
    to_second = np.hypot(np.maximum(np.abs(p[:, 1] - 4.0) - 4.0, 0.0), p[:, 0] - 8.0)
    assert np.max(np.hypot(np.minimum(to_first, to_second), p[:, 2])) < 0.75


def test_generate_refuses_a_sketch_without_a_stroke(addon, clean_scene):
    ob = lattice_block("gen block empty sketch")
    annotate_repeat(ob)
    gp = sketch("gen empty sketch", [])
    before = set(bpy.data.objects)
    activate(ob, gp)
    with pytest.raises(RuntimeError, match="Grease Pencil object 'gen empty sketch' has no stroke"):
        bpy.ops.infermod.generate()
    assert set(bpy.data.objects) == before
