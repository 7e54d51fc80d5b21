"""The Reconstruct pipeline (dissertation Ch. III B.2-B.3, Algorithms 2-4) on numpy arrays or
files: recognize templates in a scene cloud, one object at a time, and build one closed solid
per object found. The work is the core's one entry (native/include/infermod/reconstruct/
reconstruction.h), the same the CLI calls. Re-exported by ``infermod.core``; no ``bpy`` here."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from . import Cloud, ProgressCallback, _faces, _points, native

__all__ = ["ReconstructOptions", "FoundObject", "ReconstructResult", "Reconstructor", "reconstruct",
           "estimate_oriented_normals"]


class _Stage:
    """The options of one pipeline stage as attributes: ``options.search.ring``."""

    __slots__ = ("_options", "_stage")

    def __init__(self, options, stage):
        object.__setattr__(self, "_options", options)
        object.__setattr__(self, "_stage", stage)

    def __getattr__(self, name):
        return self._options[self._stage + "." + name]

    def __setattr__(self, name, value):
        self._options[self._stage + "." + name] = value

    def __dir__(self):
        return [k.split(".", 1)[1] for k in self._options.to_dict() if k.startswith(self._stage + ".")]


class ReconstructOptions:
    """Every Reconstruct option, grouped by the pipeline stage that reads it, with the core's
    defaults, ranges and meanings (``ReconstructOptions.table()``; the same table as
    ``infermod reconstruct --list-options`` and docs/options.md)::

        opts = ReconstructOptions()                         # the default preset
        opts = ReconstructOptions("dissertation")           # the dissertation's choices
        opts = ReconstructOptions(noise=0.002, max_objects=5)   # the user options, by short name
        opts = ReconstructOptions(options={"search.ring": 1})   # any option, by key
        opts.search.ring = 1                                # the same, by stage
        opts["verify.min_purity"] = 0.8

    A value is checked when it is set: an unknown key, a wrong type or a value out of range
    raises InfermodError naming the option. The short names (``user_names()``) are the ones
    ``infermod reconstruct --help`` shows: seed, viewpoint, use_viewpoint, noise, ground,
    normal_neighbors, delta_fraction, scales, max_objects, removal, build_solids."""

    def __init__(self, preset: str = "default", options: Optional[dict] = None, **user):
        object.__setattr__(self, "_values", dict(native().reconstruct_preset(str(preset))))
        for key, value in (options or {}).items():
            self[key] = value
        for name, value in user.items():
            setattr(self, name, value)

    @staticmethod
    def table() -> list:
        """Every option: dicts of key, type, range, doc (and choices)."""
        return native().reconstruct_option_table()

    @staticmethod
    def presets() -> list:
        """(name, description) of each named preset."""
        return [tuple(p) for p in native().reconstruct_presets()]

    @staticmethod
    def user_names() -> dict:
        """The short names of the options users set most: {name: key}."""
        return dict(native().reconstruct_user_options())

    @property
    def preset(self) -> str:
        return self._values["preset"]

    def __getitem__(self, key: str):
        if key not in self._values:
            native().check_reconstruct_option(key, None)  # raises, naming the nearest keys
        return self._values[key]

    def __setitem__(self, key: str, value) -> None:
        if key == "preset":
            raise KeyError("the preset is chosen when the options are made: ReconstructOptions(%r)" % (value,))
        if isinstance(value, (tuple, list, np.ndarray)):
            value = [float(x) for x in value]
        self._values[key] = native().check_reconstruct_option(key, value)

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        users = self.user_names()
        if name in users:
            return self[users[name]]
        if any(k.startswith(name + ".") for k in self._values):
            return _Stage(self, name)
        raise AttributeError("ReconstructOptions has no stage or user option %r (stages: %s; user options: %s)" % (
            name, ", ".join(sorted({k.split(".")[0] for k in self._values if "." in k})), ", ".join(users)))

    def __setattr__(self, name: str, value) -> None:
        users = self.user_names()
        if name not in users:
            raise AttributeError("%r is not a user option (%s); set any other option by key: options[%r] = ..." % (
                name, ", ".join(users), "stage.name"))
        self[users[name]] = value

    def to_dict(self) -> dict:
        """{"preset": name, key: value, ...}: what the core takes."""
        return dict(self._values)

    def changed(self) -> dict:
        """The options whose values differ from the preset's."""
        base = native().reconstruct_preset(self.preset)
        return {k: v for k, v in self._values.items() if base.get(k) != v}

    def copy(self) -> "ReconstructOptions":
        other = ReconstructOptions.__new__(ReconstructOptions)
        object.__setattr__(other, "_values", dict(self._values))
        return other

    def __eq__(self, other) -> bool:
        return isinstance(other, ReconstructOptions) and self._values == other._values

    def __repr__(self) -> str:
        changed = ", ".join("%r: %r" % kv for kv in self.changed().items())
        return "ReconstructOptions(%r%s)" % (self.preset, ", options={%s}" % changed if changed else "")


@dataclass
class FoundObject:
    """One recognized object."""

    template: str  #: the template's name
    pose: np.ndarray  #: (4, 4) float64 template -> cloud similarity, x_cloud = s R x + t
    score: float  #: mean similarity of the fitted patches times (1 - contradicted share), in [0, 1]
    root_score: float = 0.0  #: Eq. 3.7 of the root that started the match
    ring_score: float = 0.0  #: Eq. 3.9
    patches_fitted: int = 0  #: priors matched to cloud data and fitted by ICP
    patches_inferred: int = 0  #: occluded priors placed by the propagated transform
    patches_contradicted: int = 0
    found_by: str = "patches"  #: "patches" (the dissertation's seed search) or "point pairs" (the leftover sweep)
    #: the search's tolerance factor when it was found (1 = the calibrated tolerances)
    tolerance_factor: float = 1.0
    coverage: float = 0.0  #: fraction of the template surface explained by cloud points
    #: fraction of the posed template's surface visible from the scan's viewpoint that cloud points
    #: support (the whole surface's, i.e. coverage, when the cloud has no viewpoint)
    supported_share: float = 0.0
    #: RMS distance of the points it explains to its posed template surface (cloud units; the
    #: core measures it as its verification does, against the template's dense samples)
    fit_rms: float = 0.0
    removed_points: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))  #: cloud indices it explains
    scale: float = 1.0  #: the pose's uniform scale
    vertices: Optional[np.ndarray] = None  #: (V, 3) float32 closed solid in cloud coordinates, when built
    faces: Optional[np.ndarray] = None  #: (F, 3) int32
    handle: int = -1  #: Reconstructor step mode: what accept/reject/solid take
    solid_error: str = ""  #: why the solid could not be built ("" when it was, or was not asked for)

    @classmethod
    def _from_native(cls, d: dict) -> "FoundObject":
        d = dict(d)
        solid = d.pop("solid", None)
        obj = cls(**d)
        if solid is not None:
            obj.vertices, obj.faces = solid
        return obj


@dataclass
class ReconstructResult:
    """What a run found and what it left. ``write(folder)`` writes RESULT.json and the solids
    exactly as ``infermod reconstruct --out folder`` does."""

    objects: list  #: FoundObject per object kept, in the order found
    leftover: np.ndarray  #: int32 indices of active points no object explained (not the ground)
    ground: np.ndarray  #: int32 indices of the removed dominant plane
    templates: list  #: per template: name, source, tol_root/tol_ring in force, calibration counts, priors, delta, ...
    stats: dict  #: seeds, hypotheses, failures by stage, stop_reason, noise, normals_estimated, ... (as RESULT.json's)
    timings: dict  #: wall seconds by stage (as RESULT.json's timings_s)
    cloud_density: float = 0.0  #: points per unit area of the cloud recognition ran on
    cache_problem: str = ""  #: why an existing prior cache file was not used ("" when fine or absent)
    notes: list = field(default_factory=list)  #: what the run decided for the user or gave up on (a unit factor applied, a calibration fallback), one line each
    preset: str = "default"  #: the options' preset ...
    changed_options: list = field(default_factory=list)  #: ... and (key, value) of the options set otherwise
    _native: object = field(default=None, repr=False, compare=False)

    @property
    def normals_estimated(self) -> bool:
        """The cloud had no normals; the core estimated them (estimate_oriented_normals)."""
        return bool(self.stats.get("normals_estimated", False))

    def write(self, folder: str, report: str = "") -> str:
        """Writes each object's solid (``<index>_<template>.ply``) into folder and RESULT.json
        (docs/formats.md) to report (default folder/RESULT.json); returns the report's path."""
        return self._native.write(str(folder), str(report or ""))


def default_prior_cache() -> str:
    """The per-user prior library file that prior_cache="default" means:
    $XDG_CACHE_HOME/infermod/template_priors.bin, else ~/.cache/infermod/template_priors.bin
    ("" when neither folder is known: then no cache is used)."""
    return native().default_prior_cache()


def estimate_oriented_normals(positions, k: int = 16, progress: Optional[ProgressCallback] = None):
    """Unit normals for a cloud without them, by the core's one policy (the CLI's too): k-NN
    PCA, oriented by propagation. Returns (normals (N, 3) float32, how: "viewpoint" or
    "propagation")."""
    return native().estimate_oriented_normals(_points(positions, "positions"), int(k), progress)


def _cloud_input(cloud, normals):
    """A path for the core to read, or (positions, normals or None, viewpoint or None)."""
    if isinstance(cloud, (str, os.PathLike)):
        if normals is not None:
            raise ValueError("normals cannot be given with a cloud file; the file's own are used (or estimated)")
        return os.fspath(cloud)
    viewpoint = None
    if isinstance(cloud, Cloud):
        positions, viewpoint = cloud.positions, cloud.viewpoint
        normals = cloud.normals if normals is None else normals
    else:
        positions = cloud
    p = _points(positions, "cloud positions")
    if len(p) == 0:
        raise native().Error("reconstruct: the point cloud is empty")
    n = None if normals is None else _points(normals, "cloud normals", len(p))
    return p, n, None if viewpoint is None else tuple(float(x) for x in viewpoint)


def _templates(templates, units="auto") -> list:
    """[(name, path, units)] or [(name, vertices, faces or None, units)] from a dict {name: path
    or (vertices, faces)} or a sequence of (name, path) or (name, vertices, faces). faces None
    (or vertices alone) is a point-cloud template. units: one for every template ("auto", "m",
    "cm", "mm", "in", "ft" or a factor), or a dict {name: units} (the rest "auto")."""
    items = list(templates.items()) if isinstance(templates, dict) else [tuple(t) for t in templates]
    if not items:
        raise native().Error("reconstruct: the template list is empty")
    names = [str(item[0]) for item in items]
    if isinstance(units, dict):
        unknown = sorted(set(map(str, units)) - set(names))
        if unknown:
            raise ValueError("units names templates that are not given: %s" % ", ".join(unknown))
        unit_of = {n: str(units.get(n, "auto")) for n in names}
    else:
        unit_of = {n: str(units) for n in names}
    out = []
    for i, item in enumerate(items):
        if isinstance(templates, dict):
            name, mesh = item
        elif len(item) == 2:
            name, mesh = item
        elif len(item) == 3:
            name, mesh = item[0], item[1:]
        else:
            raise ValueError("templates[%d] must be (name, path) or (name, vertices, faces)" % i)
        name = str(name)
        if isinstance(mesh, (str, os.PathLike)):
            out.append((name, os.fspath(mesh), unit_of[name]))
            continue
        if isinstance(mesh, np.ndarray):
            mesh = (mesh, None)
        v, f = mesh
        v = _points(v, "template %r vertices" % (name,))
        out.append((name, v, None if f is None else _faces(f, "template %r faces" % (name,), len(v)), unit_of[name]))
    return out


def _options(options) -> dict:
    if options is None:
        return ReconstructOptions().to_dict()
    if isinstance(options, dict):
        return ReconstructOptions(options=options).to_dict()
    if not isinstance(options, ReconstructOptions):
        raise TypeError("options must be a ReconstructOptions, a dict of option keys or None, got %r" % type(options).__name__)
    return options.to_dict()


def _time_limit(seconds) -> float:
    try:
        t = float(seconds)
    except (TypeError, ValueError):
        raise ValueError("time_limit must be a number of seconds (0 = none), got %r" % (seconds,)) from None
    if not (t >= 0.0 and t != float("inf")):
        raise ValueError("time_limit must be a number of seconds >= 0 (0 = none), got %r" % (seconds,))
    return t


def _result(d: dict, objects, run) -> ReconstructResult:
    return ReconstructResult(objects=objects, leftover=d["leftover"], ground=d["ground"], templates=d["templates"],
                             stats=d["stats"], timings=d["timings"], cloud_density=d["cloud_density"],
                             cache_problem=d["cache_problem"], notes=list(d["notes"]), preset=d["preset"],
                             changed_options=[tuple(kv) for kv in d["changed_options"]], _native=run)


def reconstruct(cloud, templates, options=None, progress: Optional[ProgressCallback] = None,
                normals=None, prior_cache: str = "default", units="auto", time_limit: float = 0.0) -> ReconstructResult:
    """Recognizes the templates in the cloud and keeps every object found (the automatic mode).

    cloud: a file path (read by the core, as the CLI reads it), a Cloud, or (N, 3) positions;
    normals (N, 3) pointing out of the objects (towards the scanner) come from ``normals``, else
    the Cloud's, else are estimated. templates: {name: path or (vertices (V, 3), faces (F, 3))},
    or a sequence of (name, path) or (name, vertices, faces); a point-cloud file, or faces None,
    is a point-cloud template, meshed by the core. units: the templates' units, "auto" (read off
    their size against the cloud's, reported in notes), "m", "cm", "mm", "in", "ft" or a factor,
    or a dict {name: units}; poses map a template as given into the cloud. options:
    ReconstructOptions (or a dict of option keys). prior_cache: the prior library file, so
    templates analyzed before with the same parameters are not analyzed again: "default" (the
    per-user cache, default_prior_cache()), "" or "none" (no cache), or a path. The result's
    timings give the analysis this run paid for (first_run) and the rest (warm_total). time_limit:
    seconds the setup and the search may take (0 = none); at the limit the search stops, the
    objects found so far are kept and their solids built, notes say so and
    stats["stop_reason"] is "time limit reached" (running out during the setup is an InfermodError).

    The order is the core's: normals, prior analysis (Algorithm 1), density and noise,
    calibration on synthetic scans of each template, the scene loop, the solids. Raises
    ValueError for malformed arrays, InfermodError for an empty cloud, NaN values, an empty
    template list, a template no common unit makes fit the cloud, or bad options;
    Cancelled when progress returns False or raises."""
    run = native().Reconstructor(_cloud_input(cloud, normals), _templates(templates, units), _options(options),
                                 str(prior_cache or "none"), progress, _time_limit(time_limit))
    d = run.run_all(progress)
    return _result(d, [FoundObject._from_native(o) for o in d["objects"]], run)


class Reconstructor:
    """The scene loop one object at a time (the dissertation's semi-automatic mode)::

        r = Reconstructor(cloud, templates)
        while (obj := r.next()) is not None:
            r.accept(obj) if looks_right(obj) else r.reject(obj)
        result = r.result()

    The constructor does the setup of ``reconstruct`` (arguments and errors as there) and may
    take a while. next() finds the next candidate, whose points are still in the cloud;
    accept() removes them, reject() keeps them and the same template is not proposed near the
    same place again. Not thread-safe: call it from one thread at a time (any one: the core
    releases the GIL)."""

    def __init__(self, cloud, templates, options=None, progress: Optional[ProgressCallback] = None,
                 normals=None, prior_cache: str = "default", units="auto", time_limit: float = 0.0):
        self._native = native().Reconstructor(_cloud_input(cloud, normals), _templates(templates, units), _options(options),
                                              str(prior_cache or "none"), progress, _time_limit(time_limit))
        self._kept = []

    def next(self, progress: Optional[ProgressCallback] = None) -> Optional[FoundObject]:
        """The next candidate, or None when the evidence has run out (result().stats["stop_reason"])."""
        d = self._native.next(progress)
        return None if d is None else FoundObject._from_native(d)

    def accept(self, obj: FoundObject) -> None:
        """Keeps obj: its points leave the cloud."""
        self._native.accept(int(obj.handle))
        self._kept.append(obj)

    def reject(self, obj: FoundObject) -> None:
        """Discards obj: its points stay."""
        self._native.reject(int(obj.handle))

    def solid(self, obj: FoundObject, progress: Optional[ProgressCallback] = None) -> Tuple[np.ndarray, np.ndarray]:
        """obj's closed mesh in cloud coordinates (Algorithm 4): (vertices (V, 3) float32,
        faces (F, 3) int32); also stored on obj. Raises InfermodError when the surface cannot be
        built (too few samples)."""
        obj.vertices, obj.faces = self._native.solid(int(obj.handle), progress)
        return obj.vertices, obj.faces

    def result(self) -> ReconstructResult:
        """The objects accepted so far, the leftover points, stats and timings."""
        return _result(self._native.result(), list(self._kept), self._native)
