// Template analysis (Algorithm 1) and the prior library cache. The typed Python face, with the
// docstrings, is addon/core/__init__.py (analyze, analyze_cached, read_prior_library,
// detect_symmetries).
#include <pybind11/stl.h>

#include <cstring>
#include <filesystem>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/prior_library.h"
#include "infermod/sampling/uniform_sampling.h"

namespace infermod::python {

namespace {

template <typename T>
py::array copy_array(const T* data, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::size_t count = 1;
  for (auto s : shape) count *= static_cast<std::size_t>(s);
  if (count) std::memcpy(a.mutable_data(), data, count * sizeof(T));
  return a;
}

py::array float_points(const PointsD& p) {
  const Points f = p.cast<float>();
  return copy_array(f.data(), {static_cast<py::ssize_t>(f.rows()), 3});
}

py::array vector_array(const Eigen::VectorXd& v) { return copy_array(v.data(), {static_cast<py::ssize_t>(v.size())}); }

template <typename T>
py::array std_array(const std::vector<T>& v) { return copy_array(v.data(), {static_cast<py::ssize_t>(v.size())}); }

py::array rotations_array(const std::vector<Eigen::Matrix3d>& rs) {
  std::vector<double> flat;
  for (const auto& r : rs)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) flat.push_back(r(i, j));
  return copy_array(flat.data(), {static_cast<py::ssize_t>(rs.size()), 3, 3});
}

/// The option fields by name: one table serves defaults, parsing and the result's echo.
template <typename Fn>
void for_each_option(TemplateAnalysisOptions& o, Fn&& fn) {
  fn("delta", o.delta);
  fn("delta_fraction", o.delta_fraction);
  fn("alpha", o.alpha_degrees);
  fn("omega", o.omega);
  fn("samples", o.sample_count);
  fn("spacing", o.sample_spacing);
  fn("sample_iterations", o.sample_iterations);
  fn("subsamples", o.subsample_count);
  fn("subsample_iterations", o.subsample_iterations);
  fn("feature_angle", o.feature_angle_degrees);
  fn("occlusion_rays", o.occlusion_rays);
  fn("tau_scale", o.tau_scale);
  fn("max_ring", o.max_ring);
  fn("seed", o.seed);
}

py::dict options_to_dict(TemplateAnalysisOptions o) {
  py::dict d;
  for_each_option(o, [&](const char* name, auto& field) { d[name] = field; });
  return d;
}

TemplateAnalysisOptions options_from_dict(const py::dict& d) {
  TemplateAnalysisOptions o;
  std::size_t used = 0;
  for_each_option(o, [&](const char* name, auto& field) {
    if (!d.contains(name) || d[name].is_none()) {
      used += d.contains(name);
      return;
    }
    try {
      field = d[name].cast<std::decay_t<decltype(field)>>();
    } catch (const py::cast_error&) {
      INFERMOD_CHECK(false, "analysis parameter '" << name << "' has the wrong type");
    }
    ++used;
  });
  if (used != d.size()) {
    std::string known;
    for_each_option(o, [&](const char* name, auto&) { known += std::string(known.empty() ? "" : ", ") + name; });
    for (const auto& item : d) {
      const std::string key = py::str(item.first);
      bool found = false;
      for_each_option(o, [&](const char* name, auto&) { found = found || key == name; });
      INFERMOD_CHECK(found, "unknown analysis parameter '" << key << "' (known: " << known << ")");
    }
  }
  return o;
}

py::dict priors_to_dict(const TemplatePriors& p) {
  py::dict d;
  const auto n = static_cast<py::ssize_t>(p.size());
  d["options"] = options_to_dict(p.options);
  d["delta"] = p.delta;
  d["diagonal"] = p.diagonal;
  d["area"] = p.area;
  d["delta_clamped"] = p.delta_clamped;
  d["samples"] = float_points(p.samples);
  d["normals"] = float_points(p.sample_normals);
  d["sample_faces"] = std_array(p.sample_faces);
  d["patch_offsets"] = std_array(p.patch_offsets);
  d["patch_faces"] = std_array(p.patch_faces);
  d["subsample_offsets"] = std_array(p.subsample_offsets);
  d["subsamples"] = float_points(p.subsamples);
  std::vector<double> frames(static_cast<std::size_t>(n) * 16);
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = p.frames[static_cast<std::size_t>(i)].matrix();
    std::memcpy(frames.data() + 16 * i, m.data(), 16 * sizeof(double));
  }
  d["frames"] = copy_array(frames.data(), {n, 4, 4});
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sig = p.signatures;
  d["signatures"] = copy_array(sig.data(), {static_cast<py::ssize_t>(sig.rows()), static_cast<py::ssize_t>(sig.cols())});
  d["feature_lengths"] = vector_array(p.feature_lengths);
  d["feature_weights"] = vector_array(p.feature_weights);
  d["occlusion_weights"] = vector_array(p.occlusion_weights);
  const NeighborGraph& g = p.graph;
  const auto ne = static_cast<py::ssize_t>(g.edge_count());
  d["edges"] = copy_array(reinterpret_cast<const std::int32_t*>(g.edge_nodes.data()), {ne, 2});
  d["edge_offsets"] = copy_array(g.offsets.data(), {ne, 3});
  d["edge_canonical_offsets"] = copy_array(g.canonical_offsets.data(), {ne, 3});
  std::vector<double> rel(static_cast<std::size_t>(ne) * 16);
  for (py::ssize_t e = 0; e < ne; ++e) {
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = g.relative[static_cast<std::size_t>(e)];
    std::memcpy(rel.data() + 16 * e, m.data(), 16 * sizeof(double));
  }
  d["edge_relative"] = copy_array(rel.data(), {ne, 4, 4});
  d["max_ring"] = g.max_ring;
  d["ring_offsets"] = std_array(g.ring_offsets);
  d["ring_nodes"] = std_array(g.ring_nodes);
  d["ring_distance"] = std_array(g.ring_distance);
  const AnalysisTimings& t = p.timings;
  py::dict timings;
  timings["prepare"] = t.prepare, timings["sampling"] = t.sampling, timings["patches"] = t.patches;
  timings["subsampling"] = t.subsampling, timings["signatures"] = t.signatures, timings["features"] = t.features;
  timings["occlusion"] = t.occlusion, timings["graph"] = t.graph, timings["symmetry"] = t.symmetry;
  timings["total"] = t.total;
  d["timings"] = timings;
  d["symmetries"] = symmetries_to_dict(p.symmetries);
  return d;
}

}  // namespace

py::dict symmetries_to_dict(const Symmetries& s) {
  py::dict d;
  d["rotations"] = rotations_array(s.discrete);
  d["continuous"] = s.continuous;
  d["spherical"] = s.spherical;
  d["axis"] = copy_array(s.axis.data(), {3});
  d["center"] = copy_array(s.center.data(), {3});
  d["extent"] = s.extent;
  py::list tests;
  for (const auto& t : s.tests) {
    py::dict e;
    e["axis"] = copy_array(t.axis.data(), {3});
    e["angle_deg"] = t.angle_deg, e["mean"] = t.mean, e["tail"] = t.tail, e["passed"] = t.passed;
    tests.append(e);
  }
  d["tests"] = tests;
  return d;
}

void bind_priors(py::module_& m) {
  m.def("sample_surface", [](const py::array& vertices, const py::array& faces, std::int32_t count, double spacing,
                             int iterations, std::uint64_t seed) {
    const Points v = points_from_array(vertices, "vertices");
    const Faces f = faces_from_array(faces, "faces");
    SurfaceSamples s;
    {
      py::gil_scoped_release nogil;
      const SurfaceMesh mesh = build_surface_mesh(v, f);
      UniformSamplingOptions o;
      o.count = count;
      o.spacing = spacing;
      o.seed = seed;
      o.relaxation.iterations = iterations;
      s = uniform_sample_mesh(mesh, o);
    }
    return py::make_tuple(float_points(s.positions), std_array(s.faces));
  }, py::arg("vertices"), py::arg("faces"), py::arg("count"), py::arg("spacing") = 0.0,
     py::arg("iterations") = RelaxationOptions{}.iterations, py::arg("seed") = 1);

  m.def("analysis_defaults", []() { return options_to_dict(TemplateAnalysisOptions{}); });

  m.def("analyze_template", [](const py::array& vertices, const py::array& faces, const py::dict& params, py::object progress) {
    const Points v = points_from_array(vertices, "vertices");
    const Faces f = faces_from_array(faces, "faces");
    const TemplateAnalysisOptions o = options_from_dict(params);
    PyProgress prog(std::move(progress));
    TemplatePriors p;
    {
      py::gil_scoped_release nogil;
      p = analyze_template(v, f, o, prog);
    }
    return priors_to_dict(p);
  }, py::arg("vertices"), py::arg("faces"), py::arg("params") = py::dict(), py::arg("progress") = py::none());

  m.def("analyze_cached", [](const std::string& path, const std::string& name, const py::array& vertices,
                             const py::array& faces, const py::dict& params, py::object progress) {
    const Points v = points_from_array(vertices, "vertices");
    const Faces f = faces_from_array(faces, "faces");
    const TemplateAnalysisOptions o = options_from_dict(params);
    PyProgress prog(std::move(progress));
    bool reused = false;
    std::string problem;
    TemplatePriors p;
    {
      py::gil_scoped_release nogil;
      // No file yet is not a problem; an unreadable one is reported and rebuilt.
      PriorLibrary lib = std::filesystem::exists(path) ? PriorLibrary::load_or_empty(path, &problem) : PriorLibrary{};
      p = lib.ensure(name, v, f, o, prog, &reused);
      if (!reused) lib.save(path);
    }
    return py::make_tuple(priors_to_dict(p), reused, problem);
  }, py::arg("path"), py::arg("name"), py::arg("vertices"), py::arg("faces"), py::arg("params") = py::dict(),
     py::arg("progress") = py::none());

  m.def("detect_symmetries", [](const py::array& vertices, const py::array& faces, double mean_tolerance,
                                double tail_tolerance, std::uint64_t seed) {
    const Points v = points_from_array(vertices, "vertices");
    const Faces f = faces_from_array(faces, "faces");
    SymmetryOptions o;
    if (mean_tolerance > 0) o.mean_tolerance = mean_tolerance;
    if (tail_tolerance > 0) o.tail_tolerance = tail_tolerance;
    o.seed = seed;
    Symmetries s;
    {
      py::gil_scoped_release nogil;
      s = detect_symmetries(v, f, o);
    }
    return symmetries_to_dict(s);
  }, py::arg("vertices"), py::arg("faces"), py::arg("mean_tolerance") = 0.0, py::arg("tail_tolerance") = 0.0,
     py::arg("seed") = SymmetryOptions{}.seed);

  m.def("read_prior_library", [](const std::string& path) {
    PriorLibrary lib;
    {
      py::gil_scoped_release nogil;
      lib = PriorLibrary::load(path);
    }
    py::dict out;
    for (const auto& name : lib.names()) out[py::str(name)] = priors_to_dict(lib.get(name));
    return out;
  }, py::arg("path"));
}

}  // namespace infermod::python
