"""The bad-input matrix (tests/python/test_bad_input.py) through the add-on: every case must
leave the scene as it was and report a message naming the problem."""
import os
import sys

import bpy
import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
import box_scene as scene  # noqa: E402
from scene_datablocks import datablocks, remove_added  # noqa: E402


def snapshot():
    return (sorted(o.name for o in bpy.data.objects), sorted(c.name for c in bpy.data.collections),
            sorted(m.name for m in bpy.data.meshes))


def mesh_object(name, vertices, faces, collection):
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(vertices, float).tolist(), [], np.asarray(faces, int).tolist())
    me.update()
    ob = bpy.data.objects.new(name, me)
    collection.objects.link(ob)
    return ob


@pytest.fixture
def place(addon):
    """A collection for the test's objects; everything added is removed afterwards."""
    before = datablocks()
    coll = bpy.data.collections.new("infermod bad input")
    bpy.context.scene.collection.children.link(coll)
    yield coll
    remove_added(before)


def failing(op, **kw):
    before = snapshot()
    with pytest.raises(RuntimeError) as e:  # an operator's ERROR report raises in bpy.ops
        op(**kw)
    assert snapshot() == before
    text = str(e.value)
    assert text.strip() and not text.rstrip().endswith("Error:")
    return text


BOX = scene.box_mesh(scene.BOXES["BigBox"])


def templates(place, *meshes):
    coll = bpy.data.collections.new("infermod bad templates")
    bpy.context.scene.collection.children.link(coll)
    for i, (v, f) in enumerate(meshes):
        mesh_object("T%d" % i, v, f, coll)
    return coll


CLOUD = scene.box_surface_points((0.4, 0.3, 0.2), 2000, 1)


@pytest.mark.parametrize("cloud, meshes, match", [
    (np.ones((1, 3)), [BOX], "has one point: there is no surface"),
    (np.ones((50, 3)), [BOX], "points, all at the same place"),
    (CLOUD, [([[0, 0, 0], [0.2, 0, 0], [0.2, 0.2, 0], [0, 0.2, 0]], [[0, 1, 2], [0, 2, 3]])], "is flat"),
    (CLOUD, [(BOX[0][:3], [[0, 1, 2]])], "one triangle"),
    (CLOUD, [BOX, BOX], "are the same mesh"),
    (CLOUD, [(BOX[0] * 1e7, BOX[1])], "no common unit makes it fit"),
], ids=["one point", "identical points", "flat template", "one triangle", "same template twice", "template 1e7 too large"])
def test_reconstruct_reports_bad_input_and_leaves_the_scene(place, cloud, meshes, match):
    ob = mesh_object("infermod bad cloud", cloud, [], place)
    coll = templates(place, *meshes)
    bpy.context.view_layer.objects.active = ob
    assert match in failing(bpy.ops.infermod.reconstruct, collection=coll.name)


PCD_HEAD = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"


@pytest.mark.parametrize("name, data, match", [pytest.param(*f, id=f[0]) for f in [
    ("big.xyz", b"1 2 3\n4 1e400 6\n", "column 2 is 1e400"),
    ("name.pcd", PCD_HEAD.replace(b"FIELDS x y z", b"FIELDS x y z\xff") + b"1 2 3\n4 5 6\n", "field name 'z\\xFF' is not plain text"),
    ("token.xyz", b"1 2 3\n4 \xff\xfe 6\n", "found '\\xFF\\xFE'"),
]])
def test_import_reports_unreadable_files(place, tmp_path, name, data, match):
    path = str(tmp_path / name)
    with open(path, "wb") as fh:
        fh.write(data)
    text = failing(bpy.ops.infermod.import_cloud, filepath=path)
    assert match in text and name in text
