"""The Reconstruct binding on a synthetic scan with known poses (box_scene.py)."""
import json
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import box_scene as scene  # noqa: E402

from infermod import core  # noqa: E402


@pytest.fixture(scope="module")
def cloud(tmp_path_factory):
    return core.read_point_cloud(scene.make_scene(str(tmp_path_factory.mktemp("reconstruct"))))


@pytest.fixture(scope="module")
def templates():
    return {name: scene.box_mesh(size) for name, size in scene.BOXES.items()}


@pytest.fixture(scope="module")
def result(cloud, templates):
    calls = []
    r = core.reconstruct(cloud, templates, progress=lambda f, m: calls.append((f, m)))
    r.calls = calls
    return r


def assert_matches_truth(found):
    pairs = scene.match_found(found)
    for ti, fi, err, align in pairs:
        assert fi is not None, "truth object %d (%s) not found" % (ti, scene.INSTANCES[ti][0])
        assert err < 0.1, "truth object %d: translation error %.3f of the diameter" % (ti, err)
        assert align > 0.95, "truth object %d: rotation off by more than the box's symmetries (%.3f)" % (ti, align)


def test_options_are_the_core_table_with_checked_values():
    opts = core.ReconstructOptions()
    keys = {row["key"] for row in core.ReconstructOptions.table()}
    assert set(opts.to_dict()) == keys | {"preset"}
    assert opts.search.ring == opts["search.ring"] == 2 and opts.seed == 1
    opts.search.ring = 1
    opts.max_objects = 3  # a user option, by its short name
    assert opts.changed() == {"search.ring": 1, "search.max_objects": 3}
    with pytest.raises(core.InfermodError, match=r"search.ring must be in \[0, 2\], got 9"):
        opts.search.ring = 9
    with pytest.raises(core.InfermodError, match="did you mean search.ring"):
        opts["search.rnig"] = 1
    with pytest.raises(core.InfermodError, match="must be one of surface|box"):
        opts.removal = "fast"
    # The dissertation's choices, as the preset gives them (docs/reconstruct.md lists each).
    d = core.ReconstructOptions("dissertation")
    assert d.preset == "dissertation" and d.changed() == {}
    assert (d.search.normal_weight, d.search.sign_flips, d.sweep.enabled, d.prepare.ground, d.remove.mode) == (
        0.0, False, False, "off", "box")


def test_reconstruct_finds_every_box_at_its_pose(result, cloud):
    assert len(result.objects) == len(scene.INSTANCES)
    assert_matches_truth([(o.template, o.pose) for o in result.objects])
    for o in result.objects:
        assert o.pose.shape == (4, 4) and o.pose.dtype == np.float64
        assert 0.0 < o.score <= 1.0
        assert o.found_by in ("patches", "point pairs")
        assert o.patches_fitted >= 3 or o.found_by == "point pairs"
        assert o.removed_points.dtype == np.int32 and len(o.removed_points) > 0
        assert o.removed_points.max() < len(cloud)
        # the solid: a closed mesh around the posed box
        assert o.vertices.dtype == np.float32 and o.faces.dtype == np.int32 and len(o.faces) > 0
        center = o.vertices.mean(axis=0)
        assert np.linalg.norm(center - o.pose[:3, 3]) < 0.1 * scene.diameter(o.template)
    assert not result.normals_estimated
    assert {t["name"] for t in result.templates} == set(scene.BOXES)
    assert all(t["tol_root"] > 0 and t["tol_ring"] > 0 for t in result.templates)
    assert result.stats["ground_points"] > 0 and result.stats["stop_reason"]
    assert result.stats["noise"] == 0.0  # a clean scan measures as clean
    assert result.timings["total"] > 0
    # explained, ground and leftover points do not overlap
    explained = np.concatenate([o.removed_points for o in result.objects])
    assert len(np.intersect1d(explained, result.leftover)) == 0
    assert len(np.intersect1d(result.ground, result.leftover)) == 0
    fractions = [f for f, _ in result.calls]
    assert fractions and all(0.0 <= f <= 1.0 for f in fractions)


def test_the_faces_solid_is_the_box_itself_at_the_true_pose(cloud, templates):
    r = core.reconstruct(cloud, templates, core.ReconstructOptions(options={"solid.mesh": "faces"}))
    assert_matches_truth([(o.template, o.pose) for o in r.objects])
    truth = scene.truth_poses()
    for ti, fi, _, _ in scene.match_found([(o.template, o.pose) for o in r.objects]):
        o, (name, pose) = r.objects[fi], truth[ti]
        # Twelve triangles on the eight corners of the true box, each within 2% of its diameter
        # (the samples solid has thousands of faces and rounded corners).
        assert len(o.faces) == 12 and len(o.vertices) == 8
        v, _ = scene.box_mesh(scene.BOXES[name])
        corners = v.astype(np.float64) @ pose[:3, :3].T + pose[:3, 3]
        nearest = np.linalg.norm(o.vertices[:, None, :] - corners[None, :, :], axis=2).min(axis=1)
        assert nearest.max() < 0.02 * scene.diameter(name)


def test_a_template_whose_faces_do_not_close_gets_the_samples_solid_and_a_note(cloud, templates):
    v, f = templates["BigBox"]
    lidless = dict(templates, BigBox=(v, f[[i for i in range(len(f)) if i not in (5, 11)]]))  # the +z quad gone
    r = core.reconstruct(cloud, lidless, core.ReconstructOptions(options={"solid.mesh": "faces", "templates.fill_holes": False}))
    assert [n for n in r.notes if "template BigBox: its faces do not close" in n and "samples" in n]
    assert not [n for n in r.notes if "template SmallBox: its faces" in n]
    by_template = {o.template: o for o in r.objects}
    assert len(by_template["SmallBox"].faces) == 12 and len(by_template["BigBox"].faces) > 1000


def test_instances_larger_than_their_templates_get_their_scale(cloud, templates):
    # The scene 1.2 times larger than its boxes (the dissertation's Example 13), no scale listed.
    r = core.reconstruct((np.asarray(cloud.positions) * 1.2).astype(np.float32), templates,
                         core.ReconstructOptions(build_solids=False, options={"structure.estimate_scale": True}),
                         normals=cloud.normals)
    # The true poses with their translations scaled (match_found compares rotations apart).
    truth = [(name, np.block([[pose[:3, :3], 1.2 * pose[:3, 3:]], [pose[3:]]])) for name, pose in scene.truth_poses()]
    pairs = scene.match_found([(o.template, o.pose) for o in r.objects], truth)
    for ti, fi, err, align in pairs:
        assert fi is not None and err < 0.1 / 1.2 and align > 0.95, (ti, fi, err, align)
        assert abs(np.cbrt(np.linalg.det(r.objects[fi].pose[:3, :3])) - 1.2) < 0.02


def test_noise_is_measured_and_allowed_for(tmp_path, templates):
    # 5% of each box's largest side: 1 cm on the big boxes, 8 mm on the small one; the ground
    # takes the median box's (1 cm)
    noisy = core.read_point_cloud(scene.make_scene(str(tmp_path), noise=0.05))
    r = core.reconstruct(noisy, templates, options=core.ReconstructOptions(build_solids=False))
    assert abs(r.stats["noise"] - 0.01) < 0.0025
    assert 0.0 < r.stats["noise_allowed"] < r.stats["noise"]
    assert len(r.objects) == len(scene.INSTANCES)
    for ti, fi, err, _ in scene.match_found([(o.template, o.pose) for o in r.objects]):
        assert fi is not None and err < 0.1, "truth object %d: %s" % (ti, "not found" if fi is None else "%.3f off" % err)
    # The fit RMS of each object's points reads the scanner's noise (8 mm - 1 cm per coordinate;
    # the points it takes lie within its removal distance, so their spread is somewhat cut off).
    for o in r.objects:
        assert 0.003 < o.fit_rms < 0.015, (o.template, o.fit_rms)
    clean = core.reconstruct(noisy, templates, options=core.ReconstructOptions(build_solids=False, noise=0.0))
    assert clean.stats["noise"] == 0.0 and len(clean.objects) < len(scene.INSTANCES)


def test_one_view_is_judged_from_its_viewpoint(tmp_path, templates):
    path = scene.make_scene(str(tmp_path), views=1)
    with open(path + ".json") as fh:
        viewpoint = tuple(json.load(fh)["viewpoints"][0])
    one_view = core.read_point_cloud(path)
    r = core.reconstruct(one_view, templates, options=core.ReconstructOptions(build_solids=False, viewpoint=viewpoint))
    assert r.stats["viewpoint"]
    assert r.objects, "nothing found in the single view"
    truth = {ti: fi for ti, fi, err, _ in scene.match_found([(o.template, o.pose) for o in r.objects]) if fi is not None and err < 0.1}
    assert len(truth) == len(r.objects), "an object that matches no box"
    # One view sees at most three faces of a box, about half its surface, and scans what it sees:
    # the supported share of the visible surface is high, the whole surface's coverage is not.
    for o in r.objects:
        assert o.coverage < 0.7 and o.supported_share > max(0.6, o.coverage), (o.template, o.coverage, o.supported_share)
    plain = core.reconstruct(one_view, templates, options=core.ReconstructOptions(build_solids=False, max_objects=1))
    assert not plain.stats["viewpoint"]  # a PLY records no viewpoint
    with pytest.raises(core.InfermodError, match="viewpoint"):
        core.reconstruct(one_view, templates, options=core.ReconstructOptions(viewpoint=(0.0, float("nan"), 1.0)))


def camera_frame(viewpoint, target):
    """4x4 from the scene into a camera at viewpoint looking at target (OpenCV: +z forward)."""
    z = np.asarray(target, float) - viewpoint
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, :3] = np.stack([x, np.cross(z, x), z])
    m[:3, 3] = -m[:3, :3] @ viewpoint
    return m


def test_a_view_in_its_sensors_frame_is_judged_from_the_origin(tmp_path, templates):
    path = scene.make_scene(str(tmp_path), views=1)
    with open(path + ".json") as fh:
        viewpoint = np.asarray(json.load(fh)["viewpoints"][0], float)
    view = core.read_point_cloud(path)
    to_camera = camera_frame(viewpoint, (0.0, 0.0, 0.05))
    positions = (view.positions @ to_camera[:3, :3].T + to_camera[:3, 3]).astype(np.float32)
    normals = (view.normals @ to_camera[:3, :3].T).astype(np.float32)
    options = core.ReconstructOptions(build_solids=False)
    r = core.reconstruct(positions, templates, options, normals=normals)
    assert r.stats["viewpoint"] and any("judged from a viewpoint at the origin" in n for n in r.notes)
    assert r.objects
    back = np.linalg.inv(to_camera)
    found = scene.match_found([(o.template, back @ o.pose) for o in r.objects])
    assert sum(fi is not None and err < 0.1 for _, fi, err, _ in found) == len(r.objects), "an object that matches no box"
    # The same view in scene coordinates (a floor through the origin) is not taken for one.
    plain = core.reconstruct(view, templates, core.ReconstructOptions(build_solids=False, max_objects=1))
    assert not plain.stats["viewpoint"] and not any("viewpoint" in n for n in plain.notes)
    off = core.reconstruct(positions, templates, core.ReconstructOptions(build_solids=False, max_objects=1, use_viewpoint=False),
                           normals=normals)
    assert not off.stats["viewpoint"]


def test_step_mode_reject_then_accept(cloud, templates):
    r = core.Reconstructor(cloud, templates, core.ReconstructOptions(build_solids=False))
    first = r.next()
    assert first is not None
    r.reject(first)
    kept = []
    while (obj := r.next()) is not None:
        r.accept(obj)
        kept.append(obj)
    res = r.result()
    assert res.stats["rejected"] == 1
    assert [o.handle for o in res.objects] == [o.handle for o in kept]
    # the rejected box is not proposed again at its pose; the other two are found at theirs.
    # (Its points stay in the cloud, so partial candidates elsewhere on them may still come.)
    d = scene.diameter(first.template)
    assert all(o.template != first.template or np.linalg.norm(o.pose[:3, 3] - first.pose[:3, 3]) > 0.1 * d
               for o in kept)
    # The other instances are matched without the rejected one (which would otherwise take the
    # nearest found box of its template, however far).
    truth = scene.truth_poses()
    rejected = [ti for ti, (_, m) in enumerate(truth) if np.linalg.norm(m[:3, 3] - first.pose[:3, 3]) < 0.1 * d]
    assert len(rejected) == 1
    others = [t for ti, t in enumerate(truth) if ti not in rejected]
    for ti, fi, err, align in scene.match_found([(o.template, o.pose) for o in kept], others):
        assert fi is not None and err < 0.1 and align > 0.95, (ti, fi, err, align)
    v, f = r.solid(kept[0])
    assert len(f) > 0 and np.linalg.norm(v.mean(axis=0) - kept[0].pose[:3, 3]) < 0.1 * scene.diameter(kept[0].template)
    with pytest.raises(core.InfermodError, match="already accepted or rejected"):
        r.accept(kept[0])


def test_missing_normals_are_estimated(cloud, templates):
    bare = core.Cloud(positions=cloud.positions)
    r = core.reconstruct(bare, templates, core.ReconstructOptions(build_solids=False, max_objects=1))
    assert r.normals_estimated and len(r.objects) == 1


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # the raising callback, reported as unraisable
def test_cancel_from_the_progress_callback(cloud, templates):
    def stop(fraction, message):
        return False
    with pytest.raises(core.Cancelled):
        core.reconstruct(cloud, templates, progress=stop)

    def boom(fraction, message):
        raise RuntimeError("user pressed Esc")
    with pytest.raises(core.Cancelled):
        core.reconstruct(cloud, templates, progress=boom)

    r = core.Reconstructor(cloud, templates, core.ReconstructOptions(build_solids=False))
    with pytest.raises(core.Cancelled):
        r.next(progress=stop)


def test_bad_input(cloud, templates):
    with pytest.raises(core.InfermodError, match="point cloud is empty"):
        core.reconstruct(np.zeros((0, 3), np.float32), templates, normals=np.zeros((0, 3), np.float32))
    nan = cloud.positions.copy()
    nan[5, 1] = np.nan
    with pytest.raises(ValueError, match="cloud positions row 5 is NaN"):
        core.reconstruct(nan, templates, normals=cloud.normals)
    with pytest.raises(core.InfermodError, match="template list is empty"):
        core.reconstruct(cloud, {})
    v, f = templates["BigBox"]
    with pytest.raises(core.InfermodError, match="no common unit makes it fit; state its units"):
        core.reconstruct(cloud, {"Huge": (v * 1e7, f)})
    with pytest.raises(ValueError, match="template 'BigBox' faces names vertex 8"):
        core.reconstruct(cloud, {"BigBox": (v, f + 1)})
    with pytest.raises(ValueError, match="cloud normals has 3 rows"):
        core.reconstruct(cloud.positions, templates, normals=cloud.normals[:3])
    with pytest.raises(core.InfermodError, match="unknown reconstruct option 'ring'; did you mean search.ring"):
        core.reconstruct(cloud, templates, {"ring": 9})
    with pytest.raises(core.InfermodError, match="remove.mode must be one of surface|box"):
        core.reconstruct(cloud, templates, {"remove.mode": "fast"})
    rng = np.random.default_rng(1)
    floor = np.c_[rng.uniform(-0.5, 0.5, (20000, 2)), np.zeros(20000)].astype(np.float32)
    up = np.tile(np.float32([0, 0, 1]), (20000, 1))
    with pytest.raises(core.InfermodError, match=r"the floor plane holds every point of the cloud \(20000\); none is left"):
        core.reconstruct(floor, templates, normals=up)


def test_the_gil_is_released_while_it_runs(cloud, templates):
    """A Python thread keeps running while reconstruct works in another (the Blender operator
    relies on this: its UI timer runs beside the worker thread)."""
    import threading
    import time
    done, ticks = threading.Event(), []
    progress_threads = set()

    def work():
        try:
            core.reconstruct(cloud, templates, core.ReconstructOptions(build_solids=False),
                             progress=lambda f, m: progress_threads.add(threading.get_ident()))
        finally:
            done.set()

    t = threading.Thread(target=work)
    t0 = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.01)
    t.join()
    seconds = time.perf_counter() - t0
    assert seconds > 0.3
    # with the GIL held for the whole run there would be a tick or two; released, about one per 10 ms
    assert len(ticks) > 0.3 * seconds / 0.01
    assert progress_threads == {t.ident}  # the callback runs in the calling thread only


def test_without_the_sweep_only_the_patch_search_runs(cloud, templates):
    r = core.reconstruct(cloud, templates, core.ReconstructOptions(build_solids=False, options={"sweep.enabled": False}))
    assert r.stats["sweep_clusters"] == 0 and r.stats["sweep_objects"] == 0
    assert all(o.found_by == "patches" for o in r.objects)
    assert r.timings["sweep"] == 0.0


def test_cli_and_python_write_the_same_result(tmp_path, templates):
    """The CLI and the Python API call the same core entry and writer: for the same files and
    options, RESULT.json is the same apart from the timings, and so are the meshes."""
    import subprocess
    cloud = scene.make_scene(str(tmp_path))
    paths = {}
    for name, (v, f) in templates.items():
        paths[name] = str(tmp_path / (name + ".obj"))
        with open(paths[name], "w") as fh:
            fh.writelines("v %.9g %.9g %.9g\n" % tuple(p) for p in v)
            fh.writelines("f %d %d %d\n" % tuple(t + 1) for t in f)
    cli = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "build", "native", "infermod")
    args = [cli, "reconstruct", cloud, "--out", str(tmp_path / "cli"), "--max-objects", "2", "--set", "search.ring=1"]
    for name, path in paths.items():
        args += ["--template", "%s=%s" % (name, path)]
    subprocess.run(args, check=True, capture_output=True)
    opts = core.ReconstructOptions(max_objects=2, options={"search.ring": 1})
    core.reconstruct(cloud, paths, opts).write(str(tmp_path / "python"))

    def contents(folder):
        d = json.load(open(folder / "RESULT.json"))
        d.pop("timings_s"), d.pop("seconds")
        # Whether the calibration came from the cache tells the run's history, as the timings do.
        d["cached"] = [t.pop("calibration_cached") for t in d["templates"]]
        return d
    from_cli, from_python = contents(tmp_path / "cli"), contents(tmp_path / "python")
    # The two share the per-user caches: the Python run reused the CLI run's calibration.
    assert from_cli.pop("cached") == [False] * len(paths) and from_python.pop("cached") == [True] * len(paths)
    assert from_cli == from_python
    assert from_cli["format"] == "infermod-result" and from_cli["version"] == 1
    assert from_cli["options"] == {"preset": "default", "search.max_objects": "2", "search.ring": "1"}
    assert len(from_cli["objects"]) == 2 and all(o["mesh"] for o in from_cli["objects"])
    for o in from_cli["objects"]:
        assert (tmp_path / "cli" / o["mesh"]).read_bytes() == (tmp_path / "python" / o["mesh"]).read_bytes()



def closed_edges(faces):
    """True when every edge of the triangles is shared by exactly two of them."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def test_a_template_in_millimeters_is_recognized_by_its_size(cloud, templates):
    mm = {n: (v * 1000, f) for n, (v, f) in templates.items()}
    r = core.reconstruct(cloud, mm, options=core.ReconstructOptions(build_solids=False))
    assert sum("read as millimeters (x 0.001)" in n for n in r.notes) == 2, r.notes
    assert all(t["unit_scale"] == pytest.approx(0.001) and t["units"] == "size" for t in r.templates)
    assert len(r.objects) == len(scene.INSTANCES)
    for o in r.objects:  # a pose takes the file's millimeters into the cloud's meters
        assert np.cbrt(np.linalg.det(o.pose[:3, :3])) == pytest.approx(0.001, rel=1e-6)
    assert_matches_truth([(o.template, o.pose @ np.diag([1000.0, 1000.0, 1000.0, 1.0])) for o in r.objects])
    given = core.reconstruct(cloud, mm, options=core.ReconstructOptions(build_solids=False, max_objects=1), units="mm")
    assert all(t["units"] == "given" for t in given.templates) and not any("read as" in n for n in given.notes)
    with pytest.raises(core.InfermodError, match="BigBox with units m is .* check the units"):
        core.reconstruct(cloud, mm, units={"BigBox": "m"})
    with pytest.raises(core.InfermodError, match="expected m, dm, cm, mm, in, ft or a positive factor, got 'furlong'"):
        core.reconstruct(cloud, mm, units="furlong")
    with pytest.raises(ValueError, match="units names templates that are not given: Bigbox"):
        core.reconstruct(cloud, mm, units={"Bigbox": "mm"})


def test_a_point_cloud_template_is_meshed_and_its_solids_are_closed(cloud):
    points = {n: (scene.box_surface_points(size, 4000, i), None) for i, (n, size) in enumerate(scene.BOXES.items())}
    r = core.reconstruct(cloud, points)
    assert sum("a point cloud of 4000 points, meshed" in n for n in r.notes) == 2, r.notes
    assert all(t["from_points"] == 4000 for t in r.templates)
    assert len(r.objects) == len(scene.INSTANCES)
    assert_matches_truth([(o.template, o.pose) for o in r.objects])
    for o in r.objects:
        assert len(o.faces) > 0 and closed_edges(o.faces), "%s: the solid is not closed" % o.template
    with pytest.raises(core.InfermodError, match="is a point cloud of 150 points; at least 200 are needed"):
        core.reconstruct(cloud, {"Few": (scene.box_surface_points((0.1, 0.1, 0.1), 150, 9), None)})
