"""Bad input, case by case (issue 21): each case must raise (or report) a message that names its
problem, and every message must arrive as readable text. The cases stop before the expensive
work (analysis, calibration), so the whole matrix takes a few seconds; the one run that goes
further (random points in a volume) ends by itself with a report, and a search forced on
them is bounded by its time limit."""
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import box_scene as scene  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "blend_examples"))
from generate_templates import lattice_box  # noqa: E402

from infermod import core  # noqa: E402

BOX = scene.box_mesh(scene.BOXES["BigBox"])


def box_cloud(n=2000, seed=1):
    """Points on a box standing apart from the template's size (a cloud with extent)."""
    p = scene.box_surface_points((0.4, 0.3, 0.2), n, seed)
    return p, p / np.linalg.norm(p, axis=1, keepdims=True)


def reconstruct(positions, templates, normals=None, **kw):
    return core.reconstruct(np.asarray(positions, np.float32), templates,
                            normals=None if normals is None else np.asarray(normals, np.float32), **kw)


def flat_square():
    v = np.array([[0, 0, 0], [0.2, 0, 0], [0.2, 0.2, 0], [0, 0.2, 0]], np.float32)
    return v, np.array([[0, 1, 2], [0, 2, 3]], np.int32)


def one_triangle():
    return np.array([[0, 0, 0], [0.2, 0, 0], [0, 0.2, 0]], np.float32), np.array([[0, 1, 2]], np.int32)


def all_degenerate():
    v = np.array([[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0, 0.1, 0]], np.float32)
    return v, np.array([[0, 1, 2], [0, 0, 3]], np.int32)


def scaled_box(factor):
    v, f = BOX
    return v * np.float32(factor), f


def cloud_case(name, positions, normals, templates, error, match, **kw):
    return pytest.param(lambda: reconstruct(positions, templates, normals, **kw), error, match, id=name)


P, N = box_cloud()
CASES = [
    cloud_case("empty cloud", np.zeros((0, 3)), None, {"Box": BOX}, core.InfermodError, "point cloud is empty"),
    cloud_case("one point", np.ones((1, 3)), None, {"Box": BOX}, core.InfermodError, "point cloud has one point: there is no surface"),
    cloud_case("identical points", np.ones((500, 3)), np.tile([[0, 0, 1]], (500, 1)), {"Box": BOX}, core.InfermodError,
               "has 500 points, all at the same place"),
    cloud_case("NaN point", np.where(np.arange(len(P))[:, None] == 7, np.nan, P), N, {"Box": BOX}, ValueError,
               "cloud positions row 7 is NaN or infinite"),
    cloud_case("inf point", np.where(np.arange(len(P))[:, None] == 9, np.inf, P), N, {"Box": BOX}, ValueError,
               "cloud positions row 9 is NaN or infinite"),
    cloud_case("no templates", P, N, {}, core.InfermodError, "template list is empty"),
    cloud_case("flat template", P, N, {"Square": flat_square()}, core.InfermodError,
               "template Square is flat (its 4 vertices lie in one plane)"),
    cloud_case("one-triangle template", P, N, {"Tri": one_triangle()}, core.InfermodError, "lie in one plane, one triangle"),
    cloud_case("degenerate template", P, N, {"Sliver": all_degenerate()}, core.InfermodError,
               "template Sliver: all 2 of its faces have zero area"),
    cloud_case("template 1e6 times too large", P, N, {"Box": scaled_box(1e6)}, core.InfermodError,
               "no common unit makes it fit; state its units"),
    cloud_case("template a million times too small", P, N, {"Box": scaled_box(1e-6)}, core.InfermodError,
               "no common unit makes it fit; state its units"),
    cloud_case("template 1000 times too large, in meters", P, N, {"Box": scaled_box(1e3)}, core.InfermodError,
               "more than 100 times the cloud's extent", units="m"),
    cloud_case("the same template twice", P, N, [("A", *BOX), ("B", *BOX)], core.InfermodError,
               "templates A and B are the same mesh"),
    cloud_case("the same name twice", P, N, [("A", *BOX), ("A", *scaled_box(2))], core.InfermodError,
               "the template name 'A' is given twice"),
    cloud_case("negative time limit", P, N, {"Box": BOX}, ValueError, "time_limit must be a number of seconds >= 0",
               time_limit=-1),
]


def block():
    v, f = lattice_box((2.0, 1.0, 1.0), (8, 4, 4))
    return v, f, core.Annotations(repeat=np.flatnonzero((v[:, 0] >= 0.5 - 1e-5) & (v[:, 0] <= 1.5 + 1e-5)).tolist())


def generate_case(name, curve, error, match, annotations=None):
    def run():
        v, f, a = block()
        return core.generate(v, f, np.asarray(curve, np.float64), annotations or a,
                             params=core.GenerateParams(sample_spacing=0.07, node_spacing=0.25))
    return pytest.param(run, error, match, id=name)


CASES += [
    generate_case("curve too short", [[0, 0, 0], [1, 0, 0]], core.InfermodError, "is shorter than one template"),
    generate_case("curve crossing itself", [[0, 0, 0], [8, 0, 0], [4, 4, 0], [4, -4, 0]], core.InfermodError,
                  "self-overlapping"),
    generate_case("curve 1e30 long", [[0, 0, 0], [1e30, 0, 0]], core.InfermodError, "times as long as one template"),
    generate_case("NaN curve", [[0, 0, 0], [np.nan, 0, 0], [5, 0, 0]], ValueError, "curve point 1 is NaN"),
    generate_case("annotation id past the vertices", [[0, 0, 0], [6, 0, 0]], core.InfermodError, "names vertex",
                  core.Annotations(repeat=[10 ** 6])),
    generate_case("annotation id past 32 bits", [[0, 0, 0], [6, 0, 0]], core.InfermodError,
                  "annotations repeat[0] is 1099511627776, outside the 32-bit range",
                  core.Annotations(repeat=[2 ** 40])),
    generate_case("interchange id past 32 bits", [[0, 0, 0], [6, 0, 0]], core.InfermodError, "outside the 32-bit range",
                  core.Annotations(interchange={"s": [[1, 2], [3, -2 ** 40]]})),
    pytest.param(lambda: core.mesh_from_samples(*box_cloud(9)), core.InfermodError, "need at least 10 samples to define a surface, got 9",
                 id="mesh from 9 samples"),
]


@pytest.mark.parametrize("run, error, match", CASES)
def test_each_bad_input_names_its_problem(run, error, match):
    with pytest.raises(error) as caught:
        run()
    assert match in str(caught.value)


def write(tmp_path, name, data):
    path = str(tmp_path / name)
    with open(path, "wb") as fh:
        fh.write(data)
    return path


PCD_HEAD = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n"


FILES = [
    ("big.xyz", b"1 2 3\n4 1e400 6\n", "line 2: column 2 is 1e400; expected a finite number"),
    ("big.csv", b"1,2,3\n4,5,-1e400\n", "line 2: column 3 is -1e400"),
    ("big.pts", b"2\n1 2 3\n1e400 5 6\n", "column 1 is 1e400"),
    ("big.pcd", PCD_HEAD + b"1 2 3\n4 1e400 6\n7 8 9\n", "column 2 is 1e400, beyond the range of a 32-bit float"),
    ("name.pcd", PCD_HEAD.replace(b"FIELDS x y z", b"FIELDS x y z\xff"), "field name 'z\\xFF' is not plain text"),
    ("token.xyz", b"1 2 3\n4 \xff\xfe\xfd 6\n", "found '\\xFF\\xFE\\xFD'"),
    ("long.xyz", b"1 2 3\n4 " + b"7a" * 50000 + b" 6\n", "found '" + "7a" * 40 + "...'"),
    ("header.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float \xc3\x28\nend_header\n1\n",
     "property name \"\\xC3(\" is not plain text"),
]


@pytest.mark.parametrize("name, data, match", [pytest.param(*f, id=f[0]) for f in FILES])
def test_unreadable_files_give_readable_messages_naming_the_file(tmp_path, name, data, match):
    path = write(tmp_path, name, data)
    with pytest.raises(core.InfermodError) as caught:
        core.read_point_cloud(path)
    text = str(caught.value)
    assert path in text and match in text
    assert len(text) < len(path) + 300  # quoted content is cut, not echoed


def test_nan_points_of_an_unorganized_pcd_are_counted(tmp_path):
    path = write(tmp_path, "nan.pcd", PCD_HEAD + b"1 2 3\nnan nan nan\n4 5 6\n")
    cloud = core.read_point_cloud(path)
    assert len(cloud) == 2 and cloud.dropped_invalid == 1


def random_volume(n):
    rng = np.random.default_rng(4)
    p = rng.random((n, 3)).astype(np.float32)
    normals = rng.normal(size=(n, 3))
    return p, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def test_random_points_in_a_volume_end_by_themselves_with_a_report():
    # A cube of random points has no surface: the spread off local planes keeps up with every
    # wider ball, so the run says so and searches nothing, instead of running for minutes.
    p, n = random_volume(20000)
    r = reconstruct(p, {"Box": BOX}, n, options={"solid.build": False})
    assert len(r.objects) == 0
    assert r.stats["stop_reason"] == "not a surface"
    assert any("the cloud is not a surface at the templates' scale" in note for note in r.notes)
    # A plane of as many points with the same box is searched.
    flat = p.copy()
    flat[:, 2] = 0.0
    up = np.tile(np.float32([0, 0, 1]), (len(flat), 1))
    kept = reconstruct(flat, {"Box": BOX}, up, options={"solid.build": False, "prepare.ground": "off"})
    assert kept.stats["stop_reason"] != "not a surface"


def test_a_search_forced_on_random_points_ends_at_the_time_limit():
    # With the noise given (0), the volume check is skipped and the search never runs out of
    # seeds. The time limit ends it, in the setup (an error) or in the search (a note).
    p, n = random_volume(20000)
    try:
        r = reconstruct(p, {"Box": BOX}, n, time_limit=2.0, options={"solid.build": False, "prepare.noise": 0.0})
    except core.InfermodError as e:
        assert "the time limit of 2 s ran out during the setup" in str(e)
        return
    assert r.stats["stop_reason"] in ("time limit reached", "tolerance floor reached", "a tolerance step found nothing",
                                      "too few points left")
    if r.stats["stop_reason"] == "time limit reached":
        assert any("stopped at the time limit of 2 s" in n for n in r.notes)
