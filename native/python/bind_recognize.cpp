// Binding of the Reconstruct pipeline (recognize/reconstruct_scene.h): a Reconstructor that
// prepares the templates, calibrates and then runs the scene loop one object at a time (step
// mode), and the one-call reconstruct(). The typed Python face, with the docstrings, is
// addon/core/reconstruct.py.
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include "bind_common.h"
#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/base/error.h"
#include "infermod/recognize/reconstruct_scene.h"
#include "infermod/recognize/template_model.h"

namespace infermod::python {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Every option the binding takes, with the C++ defaults.
struct AllOptions {
  TemplateModelOptions model;
  ReconstructOptions scene;
  std::optional<Eigen::Vector3f> viewpoint;  ///< the cloud's scanner position (one view), if known
};

/// The option fields by name: one table serves defaults, parsing and unknown-key errors.
/// fn(name, getter() -> py::object, setter(py::handle)).
template <typename Fn>
void for_each_option(AllOptions& o, Fn&& fn) {
  auto num = [&](const char* name, auto& field) {
    using T = std::decay_t<decltype(field)>;
    fn(name, [&field]() { return py::cast(field); }, [&field](py::handle v) { field = v.cast<T>(); });
  };
  auto& an = o.model.analysis;
  auto& s = o.scene;
  num("delta", an.delta);
  num("delta_fraction", an.delta_fraction);
  // alpha filters both the template patches (Eq. 3.1) and the cloud patches: one value.
  fn("alpha", [&]() { return py::cast(an.alpha_degrees); },
     [&](py::handle v) { an.alpha_degrees = s.hypothesis.alpha_degrees = v.cast<double>(); });
  num("omega", an.omega);
  num("ring", s.hypothesis.ring);
  num("kappa", s.kappa);
  num("normal_weight", s.normal_weight);
  num("sign_flips", s.sign_flips);
  num("tol_root", s.tol_root);
  num("tol_ring", s.tol_ring);
  num("scales", s.hypothesis.scales);
  num("estimate_scale", s.estimate_scale);
  fn("removal", [&]() { return py::cast(std::string(s.removal.mode == RemovalMode::BoundingBox ? "box" : "surface")); },
     [&](py::handle v) {
       const auto m = v.cast<std::string>();
       INFERMOD_CHECK(m == "surface" || m == "box", "option 'removal' must be 'surface' or 'box', got '" << m << "'");
       s.removal.mode = m == "box" ? RemovalMode::BoundingBox : RemovalMode::Surface;
     });
  fn("ground", [&]() { return py::cast(std::string(s.ground == GroundRemoval::Off ? "off" : s.ground == GroundRemoval::On ? "on" : "auto")); },
     [&](py::handle v) {
       const auto g = v.cast<std::string>();
       INFERMOD_CHECK(g == "auto" || g == "on" || g == "off", "option 'ground' must be 'auto', 'on' or 'off', got '" << g << "'");
       s.ground = g == "off" ? GroundRemoval::Off : g == "on" ? GroundRemoval::On : GroundRemoval::Auto;
     });
  num("max_objects", s.max_objects);
  num("sweep", s.sweep);
  num("sweep_pool", s.sweep_pool);
  num("rank_noisy_by_coverage", s.rank_noisy_by_coverage);
  num("max_patch_points", s.max_patch_points);
  num("noise", s.noise);
  num("sparse_normal_points", s.sparse_normal_points);
  num("use_viewpoint", s.use_viewpoint);
  num("empty_gap_cells", s.visibility.empty_gap_cells);
  num("max_below_ground", s.max_below_ground);
  fn("viewpoint", [&]() { return o.viewpoint ? py::cast(std::vector<float>{o.viewpoint->x(), o.viewpoint->y(), o.viewpoint->z()}) : py::object(py::none()); },
     [&](py::handle v) {
       if (v.is_none()) return o.viewpoint.reset();
       const auto xyz = v.cast<std::vector<float>>();
       INFERMOD_CHECK(xyz.size() == 3 && Eigen::Vector3f(xyz[0], xyz[1], xyz[2]).allFinite(), "option 'viewpoint' must be 3 finite numbers or None");
       o.viewpoint = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
     });
  // One seed for the analysis and the search, as the CLI does.
  fn("seed", [&]() { return py::cast(s.seed); }, [&](py::handle v) { s.seed = an.seed = v.cast<std::uint64_t>(); });
  num("build_solids", s.build_solids);
}

py::dict options_to_dict(AllOptions o) {
  py::dict d;
  for_each_option(o, [&](const char* name, auto get, auto) { d[name] = get(); });
  return d;
}

AllOptions options_from_dict(const py::dict& d) {
  AllOptions o;
  std::string known;
  for_each_option(o, [&](const char* name, auto, auto) { known += std::string(known.empty() ? "" : ", ") + name; });
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    bool found = false;
    for_each_option(o, [&](const char* name, auto, auto set) {
      if (key != name) return;
      found = true;
      if (item.second.is_none()) return;
      try {
        set(item.second);
      } catch (const py::cast_error&) {
        INFERMOD_CHECK(false, "option '" << name << "' has the wrong type");
      }
    });
    INFERMOD_CHECK(found, "unknown reconstruct option '" << key << "' (known: " << known << ")");
  }
  return o;
}

py::array pose_array(const Similarity& t) {
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = t.matrix();
  py::array_t<double> a(std::vector<py::ssize_t>{4, 4}, std::vector<py::ssize_t>{4 * sizeof(double), sizeof(double)});
  std::memcpy(a.mutable_data(), m.data(), 16 * sizeof(double));
  return a;
}

py::tuple solid_tuple(ObjectSolid solid) {
  return py::make_tuple(array_from_points(std::move(solid.mesh.vertices)), array_from_faces(std::move(solid.mesh.faces)));
}

struct TemplateInput {
  std::string name;
  Mesh mesh;
};

/// Owns the prepared templates (SceneReconstructor keeps a reference to them) and the objects
/// handed to Python, by handle.
class Reconstructor {
 public:
  Reconstructor(const py::array& points, const py::array& normals, const py::list& templates, const py::dict& options,
                const std::string& prior_cache, py::object progress) {
    const auto t0 = Clock::now();
    cloud_.positions = points_from_array(points, "points");
    cloud_.normals = points_from_array(normals, "normals");
    INFERMOD_CHECK(cloud_.positions.rows() > 0, "reconstruct: the point cloud is empty");
    INFERMOD_CHECK(cloud_.normals.rows() == cloud_.positions.rows(),
                   "normals has " << cloud_.normals.rows() << " rows but points has " << cloud_.positions.rows());
    validate_point_cloud(cloud_, "point cloud");
    INFERMOD_CHECK(py::len(templates) > 0, "reconstruct: the template list is empty");
    const AllOptions o = options_from_dict(options);
    options_ = o.scene;
    cloud_.viewpoint = o.viewpoint;
    std::vector<TemplateInput> inputs;
    for (std::size_t i = 0; i < py::len(templates); ++i) {
      const py::tuple t = templates[i].cast<py::tuple>();
      INFERMOD_CHECK(t.size() == 3, "template " << i << " must be (name, vertices, faces)");
      TemplateInput in;
      in.name = t[0].cast<std::string>();
      for (const auto& prev : inputs) INFERMOD_CHECK(prev.name != in.name, "the template name '" << in.name << "' is given twice");
      in.mesh.vertices = points_from_array(t[1].cast<py::array>(), ("template " + in.name + " vertices").c_str());
      in.mesh.faces = faces_from_array(t[2].cast<py::array>(), "template " + in.name + " faces");
      inputs.push_back(std::move(in));
    }
    PyProgress prog(std::move(progress));
    py::gil_scoped_release nogil;
    // Checked before the analysis and calibration: calibration scans each template at the
    // cloud's density, so a template in the wrong units would cost millions of points.
    const double extent = (cloud_.positions.colwise().maxCoeff() - cloud_.positions.colwise().minCoeff()).norm();
    for (const auto& in : inputs) {
      validate_mesh(in.mesh, ("template " + in.name).c_str());
      INFERMOD_CHECK(in.mesh.vertices.rows() > 0 && in.mesh.faces.rows() > 0, "template " << in.name << " has no faces");
      const double d = (in.mesh.vertices.colwise().maxCoeff() - in.mesh.vertices.colwise().minCoeff()).norm();
      INFERMOD_CHECK(d <= 100.0 * std::max(extent, 1e-12),
                     "template " << in.name << " (diameter " << d << ") is more than 100 times larger than the cloud (extent "
                                 << extent << "): check the units");
    }
    PriorLibrary library;
    if (!prior_cache.empty() && std::filesystem::exists(prior_cache))
      library = PriorLibrary::load_or_empty(prior_cache, &cache_problem_);
    double density = 0.0;
    {
      KdTree tree(cloud_.positions);
      density = measure_cloud_density(cloud_.positions, tree, options_.seed);
    }
    auto t = Clock::now();
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      prog.step(0.3 * static_cast<double>(i) / static_cast<double>(inputs.size()), "analyzing template " + inputs[i].name);
      models_.push_back(prepare_template(inputs[i].name, std::move(inputs[i].mesh), o.model,
                                         prior_cache.empty() ? nullptr : &library, prog, density));
    }
    analysis_s_ = since(t);
    if (!prior_cache.empty()) library.save(prior_cache);
    t = Clock::now();
    prog.step(0.3, "calibrating tolerances");
    options_.noise = scene_noise(cloud_, models_, options_);
    calibrate_tolerances(models_, density, options_, prog);
    calibration_s_ = since(t);
    prog.step(0.6, "indexing the cloud");
    scene_ = std::make_unique<SceneReconstructor>(cloud_, models_, options_, prog);
    setup_s_ = since(t0);
  }

  /// The next candidate as a dict (with "handle"), or None.
  py::object next(py::object progress) {
    PyProgress prog(std::move(progress));
    std::optional<ReconstructedObject> obj;
    {
      py::gil_scoped_release nogil;
      obj = scene_->next(prog);
    }
    if (!obj) return py::none();
    const int handle = next_handle_++;
    objects_.emplace(handle, std::move(*obj));
    return object_dict(handle);
  }

  void accept(int handle) {
    const ReconstructedObject& o = find(handle, "accept");
    INFERMOD_CHECK(!decided_.count(handle), "object " << handle << " was already accepted or rejected");
    decided_[handle] = true;
    py::gil_scoped_release nogil;
    scene_->accept(o);
  }

  void reject(int handle) {
    const ReconstructedObject& o = find(handle, "reject");
    INFERMOD_CHECK(!decided_.count(handle), "object " << handle << " was already accepted or rejected");
    decided_[handle] = false;
    py::gil_scoped_release nogil;
    scene_->reject(o);
  }

  py::tuple solid(int handle, py::object progress) {
    const ReconstructedObject& o = find(handle, "solid");
    PyProgress prog(std::move(progress));
    ObjectSolid s;
    {
      py::gil_scoped_release nogil;
      const auto t = Clock::now();
      s = scene_->build_solid(o, prog);
      solids_s_ += since(t);
    }
    return solid_tuple(std::move(s));
  }

  py::dict result() const {
    const ReconstructResult r = scene_->result();
    py::dict d;
    d["leftover"] = array_from_indices(Indices(r.leftover));
    d["ground"] = array_from_indices(Indices(r.ground));
    d["cloud_density"] = r.cloud_density;
    const ReconstructStats& s = r.stats;
    py::dict stats;
    stats["seeds"] = s.seeds, stats["hypotheses"] = s.hypotheses, stats["structure_failures"] = s.structure_failures;
    stats["verification_failures"] = s.verification_failures, stats["duplicates"] = s.duplicates, stats["repeats"] = s.repeats;
    stats["rejected"] = s.rejected, stats["tolerance_steps"] = s.tolerance_steps;
    stats["final_tolerance_factor"] = s.final_tolerance_factor, stats["ground_points"] = s.ground_points;
    stats["stop_reason"] = s.stop_reason;
    stats["sweep_clusters"] = s.sweep_clusters, stats["sweep_objects"] = s.sweep_objects;
    stats["recognition_points"] = s.recognition_points, stats["noise"] = s.noise, stats["noise_allowed"] = s.noise_allowed;
    stats["sparse_normals"] = s.sparse_normals, stats["viewpoint"] = s.viewpoint;
    d["stats"] = stats;
    const ReconstructTimings& t = r.timings;
    py::dict timings;
    timings["analysis"] = analysis_s_, timings["calibration"] = calibration_s_, timings["setup"] = setup_s_;
    timings["prepare"] = t.prepare, timings["ground"] = t.ground, timings["search"] = t.search;
    timings["structure"] = t.structure, timings["challenge"] = t.challenge, timings["sweep"] = t.sweep;
    timings["solids"] = solids_s_;
    timings["total"] = setup_s_ + t.search + t.structure + t.challenge + t.sweep + solids_s_;
    d["timings"] = timings;
    py::list templates;
    for (std::size_t i = 0; i < models_.size(); ++i) {
      const TemplateModel& m = models_[i];
      py::dict tm;
      tm["name"] = m.name, tm["tol_root"] = r.start_tolerances[i].root, tm["tol_ring"] = r.start_tolerances[i].ring;
      tm["calibrated_tol_root"] = m.tol_root, tm["calibrated_tol_ring"] = m.tol_ring;
      tm["calibration_seeds"] = m.calibration_seeds, tm["calibration_matches"] = m.calibration_matches;
      tm["priors"] = m.priors.size(), tm["priors_reused"] = m.priors_reused, tm["winding_flipped"] = m.winding_flipped;
      tm["delta"] = m.priors.delta, tm["diameter"] = m.diameter, tm["analysis_seconds"] = m.analysis_seconds;
      templates.append(tm);
    }
    d["templates"] = templates;
    d["cache_problem"] = cache_problem_;
    return d;
  }

  /// Runs the loop to the end, keeping every object, then builds the solids when asked.
  py::dict run_all(py::object progress) {
    PyProgress prog(std::move(progress));
    std::vector<int> kept;
    {
      py::gil_scoped_release nogil;
      while (auto obj = scene_->next(prog)) {
        scene_->accept(*obj);
        py::gil_scoped_acquire gil;  // objects_ is only touched with the GIL held
        const int h = next_handle_++;
        objects_.emplace(h, std::move(*obj));
        decided_[h] = true;
        kept.push_back(h);
      }
    }
    py::list objects;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      py::dict od = object_dict(kept[k]);
      od["solid"] = py::none();
      od["solid_error"] = "";
      if (options_.build_solids) {
        // One object whose surface cannot be built (too few samples) must not lose the
        // others: its error is reported with it. A cancellation still ends the run.
        ObjectSolid s;
        std::string problem;
        {
          py::gil_scoped_release nogil;
          prog.step(0.99, "solid " + std::to_string(k + 1) + " of " + std::to_string(kept.size()));
          const auto t = Clock::now();
          try {
            s = scene_->build_solid(objects_.at(kept[k]), prog);
          } catch (const Cancelled&) {
            throw;
          } catch (const Error& e) {
            problem = e.what();
          }
          solids_s_ += since(t);
        }
        if (problem.empty()) od["solid"] = solid_tuple(std::move(s));
        od["solid_error"] = problem;
      }
      objects.append(od);
    }
    py::dict d = result();
    d["objects"] = objects;
    return d;
  }

 private:
  const ReconstructedObject& find(int handle, const char* what) const {
    const auto it = objects_.find(handle);
    INFERMOD_CHECK(it != objects_.end(), what << ": no object with handle " << handle);
    return it->second;
  }

  py::dict object_dict(int handle) const {
    const ReconstructedObject& o = objects_.at(handle);
    py::dict d;
    d["handle"] = handle;
    d["template"] = o.template_name;
    d["found_by"] = o.found_by;
    d["pose"] = pose_array(o.pose);
    d["scale"] = o.pose.scale;
    d["score"] = o.score, d["root_score"] = o.root_score, d["ring_score"] = o.ring_score;
    d["patches_fitted"] = o.patches_fitted, d["patches_inferred"] = o.patches_inferred;
    d["patches_contradicted"] = o.patches_contradicted;
    d["removed_points"] = array_from_indices(Indices(o.removed_points));
    d["coverage"] = o.verification.coverage;
    return d;
  }

  PointCloud cloud_;
  ReconstructOptions options_;
  std::vector<TemplateModel> models_;  // before scene_, which refers to it
  std::unique_ptr<SceneReconstructor> scene_;
  std::map<int, ReconstructedObject> objects_;
  std::map<int, bool> decided_;  // true = accepted
  int next_handle_ = 0;
  std::string cache_problem_;
  double analysis_s_ = 0, calibration_s_ = 0, setup_s_ = 0, solids_s_ = 0;
};

}  // namespace

void bind_recognize(py::module_& m) {
  m.def("reconstruct_defaults", []() { return options_to_dict(AllOptions{}); });

  m.def("estimate_oriented_normals", [](const py::array& positions, int k, py::object progress) {
    PointCloud c;
    c.positions = points_from_array(positions, "positions");
    PyProgress prog(std::move(progress));
    NormalOrientation how;
    {
      py::gil_scoped_release nogil;
      validate_point_cloud(c, "positions");
      how = estimate_oriented_normals(c, k, prog);
    }
    return py::make_tuple(array_from_points(std::move(c.normals)), std::string(to_string(how)));
  }, py::arg("positions"), py::arg("k") = 16, py::arg("progress") = py::none());

  py::class_<Reconstructor>(m, "Reconstructor")
      .def(py::init<const py::array&, const py::array&, const py::list&, const py::dict&, const std::string&, py::object>(),
           py::arg("points"), py::arg("normals"), py::arg("templates"), py::arg("options") = py::dict(),
           py::arg("prior_cache") = std::string(), py::arg("progress") = py::none())
      .def("next", &Reconstructor::next, py::arg("progress") = py::none())
      .def("accept", &Reconstructor::accept, py::arg("handle"))
      .def("reject", &Reconstructor::reject, py::arg("handle"))
      .def("solid", &Reconstructor::solid, py::arg("handle"), py::arg("progress") = py::none())
      .def("result", &Reconstructor::result)
      .def("run_all", &Reconstructor::run_all, py::arg("progress") = py::none());

  m.def("reconstruct", [](const py::array& points, const py::array& normals, const py::list& templates, const py::dict& options,
                          const std::string& prior_cache, py::object progress) {
    Reconstructor r(points, normals, templates, options, prior_cache, progress);
    return r.run_all(progress);
  }, py::arg("points"), py::arg("normals"), py::arg("templates"), py::arg("options") = py::dict(),
     py::arg("prior_cache") = std::string(), py::arg("progress") = py::none());
}

}  // namespace infermod::python
