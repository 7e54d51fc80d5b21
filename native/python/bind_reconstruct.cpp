// Binding of Reconstruct (reconstruct/reconstruction.h): the option table and presets, and a
// Reconstructor over the core's one entry (step mode: next/accept/reject; run_all; write). The
// typed Python face, with the docstrings, is addon/core/reconstruct.py.
#include <pybind11/stl.h>

#include <cstring>
#include <map>

#include "bind_common.h"
#include "infermod/base/error.h"
#include "infermod/priors/prior_cache_location.h"
#include "infermod/reconstruct/option_table.h"
#include "infermod/reconstruct/reconstruction.h"
#include "infermod/reconstruct/result_file.h"

namespace infermod::python {
namespace {

OptionValue option_value_of(const py::handle& v, const OptionInfo& info) {
  if (v.is_none()) return std::vector<double>{};
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<std::int64_t>();
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  try {
    return v.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw Error("option " + info.key + " takes a " + option_type_name(info.type) + ", got " +
                std::string(py::str(py::type::of(v).attr("__name__"))));
  }
}

py::object python_value(const OptionValue& v, const OptionInfo& info) {
  if (info.type == OptionType::Point) {
    const auto& p = std::get<std::vector<double>>(v);
    return p.empty() ? py::object(py::none()) : py::object(py::make_tuple(p[0], p[1], p[2]));
  }
  return std::visit([](const auto& x) { return py::object(py::cast(x)); }, v);
}

py::object python_value(const ResultValue& v) {
  return std::visit([](const auto& x) { return py::object(py::cast(x)); }, v);
}

py::dict fields_dict(const ResultFields& fields) {
  py::dict d;
  for (const auto& [name, value] : fields) d[py::str(name)] = python_value(value);
  return d;
}

/// Options from {"preset": name, "stage.name": value, ...}.
ReconstructOptions options_from_dict(const py::dict& d) {
  std::string preset = "default";
  if (d.contains("preset")) preset = d["preset"].cast<std::string>();
  ReconstructOptions o = reconstruct_preset(preset);
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (key == "preset") continue;
    const OptionInfo info = option_info(key);
    set_option(o, key, option_value_of(item.second, info));
  }
  return o;
}

py::dict options_dict(const ReconstructOptions& o) {
  py::dict d;
  d["preset"] = o.preset;
  for (const OptionInfo& info : option_table()) d[py::str(info.key)] = python_value(get_option(o, info.key), info);
  return d;
}

py::array pose_array(const Similarity& t) {
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = t.matrix();
  py::array_t<double> a(std::vector<py::ssize_t>{4, 4}, std::vector<py::ssize_t>{4 * sizeof(double), sizeof(double)});
  std::memcpy(a.mutable_data(), m.data(), 16 * sizeof(double));
  return a;
}

py::object solid_tuple(const std::optional<ObjectSolid>& solid) {
  if (!solid) return py::none();
  Points v = solid->mesh.vertices;
  Faces f = solid->mesh.faces;
  return py::make_tuple(array_from_points(std::move(v)), array_from_faces(std::move(f)));
}

/// The cloud: a file path, or (positions, normals or None, viewpoint or None).
void read_cloud(const py::object& cloud, ReconstructionInput& in) {
  if (py::isinstance<py::str>(cloud)) {
    ReconstructionInput read = read_reconstruction_input(cloud.cast<std::string>(), {});
    in.cloud = std::move(read.cloud);
    in.cloud_source = std::move(read.cloud_source);
    return;
  }
  const py::tuple t = cloud.cast<py::tuple>();
  INFERMOD_CHECK(t.size() == 3, "reconstruct: the cloud must be a path or (positions, normals, viewpoint)");
  in.cloud.positions = points_from_array(t[0].cast<py::array>(), "cloud positions");
  if (!t[1].is_none()) {
    in.cloud.normals = points_from_array(t[1].cast<py::array>(), "cloud normals");
    INFERMOD_CHECK(in.cloud.normals.rows() == in.cloud.positions.rows(),
                   "cloud normals has " << in.cloud.normals.rows() << " rows but positions has " << in.cloud.positions.rows());
  }
  if (!t[2].is_none()) {
    const auto xyz = t[2].cast<std::vector<float>>();
    INFERMOD_CHECK(xyz.size() == 3 && Eigen::Vector3f(xyz[0], xyz[1], xyz[2]).allFinite(), "the cloud's viewpoint must be 3 finite numbers");
    in.cloud.viewpoint = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
  }
}

/// The templates: (name, path[, units]) or (name, vertices, faces or None[, units]) each; no
/// faces is a point-cloud template.
void read_templates(const py::list& templates, ReconstructionInput& in) {
  for (std::size_t i = 0; i < py::len(templates); ++i) {
    const py::tuple t = templates[i].cast<py::tuple>();
    INFERMOD_CHECK(t.size() >= 2 && t.size() <= 4,
                   "template " << i << " must be (name, path[, units]) or (name, vertices, faces[, units])");
    const std::string name = t[0].cast<std::string>();
    if (py::isinstance<py::str>(t[1])) {
      INFERMOD_CHECK(t.size() <= 3, "template " << name << ": (name, path) takes one more item at most, the units");
      in.templates.push_back(read_template(name, t[1].cast<std::string>(), t.size() == 3 ? t[2].cast<std::string>() : "auto"));
      continue;
    }
    INFERMOD_CHECK(t.size() >= 3, "template " << name << ": give (name, vertices, faces), with faces None for a point cloud");
    TemplateInput ti;
    ti.name = name;
    ti.mesh.vertices = points_from_array(t[1].cast<py::array>(), ("template " + name + " vertices").c_str());
    if (!t[2].is_none()) ti.mesh.faces = faces_from_array(t[2].cast<py::array>(), "template " + name + " faces");
    if (t.size() == 4) ti.units = t[3].cast<std::string>();
    in.templates.push_back(std::move(ti));
  }
}

/// Owns the core's Reconstruction and the objects handed to Python, by handle.
class Reconstructor {
 public:
  Reconstructor(const py::object& cloud, const py::list& templates, const py::dict& options, const std::string& prior_cache,
                py::object progress, double time_limit) {
    ReconstructionInput in;
    read_cloud(cloud, in);
    read_templates(templates, in);
    in.priors_cache = resolve_prior_cache(prior_cache);
    in.time_limit = time_limit;
    const ReconstructOptions o = options_from_dict(options);
    PyProgress prog(std::move(progress));
    py::gil_scoped_release nogil;
    run_ = std::make_unique<Reconstruction>(std::move(in), o, prog);
  }

  py::object next(py::object progress) {
    PyProgress prog(std::move(progress));
    std::optional<ReconstructedObject> obj;
    {
      py::gil_scoped_release nogil;
      obj = run_->next(prog);
    }
    if (!obj) return py::none();
    const int handle = next_handle_++;
    objects_.emplace(handle, std::move(*obj));
    return object_dict(handle);
  }

  void accept(int handle) {
    const ReconstructedObject& o = undecided(handle, "accept");
    decided_[handle] = true;
    kept_.push_back(handle);
    py::gil_scoped_release nogil;
    run_->accept(o);
  }

  void reject(int handle) {
    const ReconstructedObject& o = undecided(handle, "reject");
    decided_[handle] = false;
    py::gil_scoped_release nogil;
    run_->reject(o);
  }

  py::object solid(int handle, py::object progress) {
    ReconstructedObject& o = find(handle, "solid");
    PyProgress prog(std::move(progress));
    try {
      py::gil_scoped_release nogil;
      o.solid = run_->build_solid(o, prog);
      o.solid_error.clear();
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      o.solid.reset();
      o.solid_error = e.what();  // RESULT.json says why (write)
      throw;
    }
    return solid_tuple(o.solid);
  }

  /// Runs the loop to the end, keeping every object, then builds the solids (options.solid.build).
  py::dict run_all(py::object progress) {
    PyProgress prog(std::move(progress));
    {
      py::gil_scoped_release nogil;
      while (auto obj = run_->next(prog)) {
        run_->accept(*obj);
        py::gil_scoped_acquire gil;  // the maps are only touched with the GIL held
        const int h = next_handle_++;
        objects_.emplace(h, std::move(*obj));
        decided_[h] = true;
        kept_.push_back(h);
      }
    }
    if (run_->options().solid.build) {
      std::vector<ReconstructedObject> built;
      for (const int h : kept_) built.push_back(objects_.at(h));
      {
        py::gil_scoped_release nogil;
        run_->build_solids(built, prog);
      }
      for (std::size_t k = 0; k < kept_.size(); ++k) objects_.at(kept_[k]) = std::move(built[k]);
    }
    py::dict d = result();
    py::list objects;
    for (const int h : kept_) objects.append(object_dict(h));
    d["objects"] = objects;
    return d;
  }

  py::dict result() const {
    const ReconstructResult r = full_result();
    py::dict d;
    d["leftover"] = array_from_indices(Indices(r.leftover));
    d["ground"] = array_from_indices(Indices(r.ground));
    d["cloud_density"] = r.cloud_density;
    d["stats"] = fields_dict(stat_fields(r.stats));
    d["timings"] = fields_dict(timing_fields(r.timings));
    py::list templates;
    for (const TemplateSummary& t : r.templates) {
      py::dict tm;
      tm["name"] = t.name, tm["source"] = t.source, tm["tol_root"] = t.start.root, tm["tol_ring"] = t.start.ring;
      tm["calibrated_tol_root"] = t.calibrated_tol_root, tm["calibrated_tol_ring"] = t.calibrated_tol_ring;
      tm["calibration_seeds"] = t.calibration_seeds, tm["calibration_matches"] = t.calibration_matches;
      tm["calibration_cached"] = t.calibration_cached;
      tm["priors"] = t.priors, tm["priors_reused"] = t.priors_reused, tm["winding_flipped"] = t.winding_flipped;
      tm["holes_filled"] = t.holes_filled, tm["delta"] = t.delta, tm["diameter"] = t.diameter, tm["analysis_seconds"] = t.analysis_seconds;
      tm["unit_scale"] = t.unit_scale, tm["units"] = t.units, tm["from_points"] = t.from_points;
      templates.append(tm);
    }
    d["templates"] = templates;
    d["cache_problem"] = r.cache_problem;
    d["notes"] = r.notes;
    d["preset"] = r.preset;
    d["changed_options"] = r.changed_options;
    return d;
  }

  /// RESULT.json and the solids' meshes (reconstruct/result_file.h).
  std::string write(const std::string& folder, const std::string& report) const {
    const ReconstructResult r = full_result();
    py::gil_scoped_release nogil;
    return write_reconstruction(r, folder, report);
  }

 private:
  /// The core's result, with the solids built here on the kept objects.
  ReconstructResult full_result() const {
    ReconstructResult r = run_->result();
    for (std::size_t k = 0; k < kept_.size() && k < r.objects.size(); ++k) {
      const ReconstructedObject& mine = objects_.at(kept_[k]);
      r.objects[k].solid = mine.solid;
      r.objects[k].solid_error = mine.solid_error;
    }
    return r;
  }

  ReconstructedObject& find(int handle, const char* what) {
    const auto it = objects_.find(handle);
    INFERMOD_CHECK(it != objects_.end(), what << ": no object with handle " << handle);
    return it->second;
  }

  const ReconstructedObject& undecided(int handle, const char* what) {
    const ReconstructedObject& o = find(handle, what);
    INFERMOD_CHECK(!decided_.count(handle), "object " << handle << " was already accepted or rejected");
    return o;
  }

  py::dict object_dict(int handle) const {
    const ReconstructedObject& o = objects_.at(handle);
    py::dict d;
    d["handle"] = handle;
    d["template"] = o.template_name;
    d["found_by"] = o.found_by;
    d["tolerance_factor"] = o.tolerance_factor;
    d["pose"] = pose_array(o.pose);
    d["scale"] = o.pose.scale;
    d["score"] = o.score, d["root_score"] = o.root_score, d["ring_score"] = o.ring_score;
    d["patches_fitted"] = o.patches_fitted, d["patches_inferred"] = o.patches_inferred;
    d["patches_contradicted"] = o.patches_contradicted;
    d["removed_points"] = array_from_indices(Indices(o.removed_points));
    d["coverage"] = o.verification.coverage;
    d["supported_share"] = o.verification.supported_share();
    d["fit_rms"] = o.fit_rms;
    d["solid"] = solid_tuple(o.solid);
    d["solid_error"] = o.solid_error;
    return d;
  }

  std::unique_ptr<Reconstruction> run_;
  std::map<int, ReconstructedObject> objects_;
  std::map<int, bool> decided_;  // true = accepted
  std::vector<int> kept_;        // accepted handles, in order
  int next_handle_ = 0;
};

py::list table_list() {
  py::list out;
  for (const OptionInfo& info : option_table()) {
    py::dict d;
    d["key"] = info.key, d["type"] = option_type_name(info.type), d["range"] = info.range, d["doc"] = info.doc;
    d["choices"] = info.choices;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_reconstruct(py::module_& m) {
  m.def("reconstruct_option_table", &table_list);
  m.def("reconstruct_preset", [](const std::string& name) { return options_dict(reconstruct_preset(name)); });
  m.def("reconstruct_presets", []() {
    py::list out;
    for (const auto& n : preset_names()) out.append(py::make_tuple(n, preset_description(n)));
    return out;
  });
  m.def("reconstruct_user_options", []() {
    py::list out;
    for (const UserOption& u : user_options()) out.append(py::make_tuple(u.name, u.key));
    return out;
  });
  // A value as the option takes it (its Python type), or InfermodError naming the problem.
  m.def("check_reconstruct_option", [](const std::string& key, const py::object& value) {
    const OptionInfo info = option_info(key);
    ReconstructOptions o;
    set_option(o, key, option_value_of(value, info));
    return python_value(get_option(o, key), info);
  });
  m.def("default_prior_cache", &default_prior_cache);
  m.def("check_reconstruct_options", [](const py::dict& options) { check_options(options_from_dict(options)); });

  py::class_<Reconstructor>(m, "Reconstructor")
      .def(py::init<const py::object&, const py::list&, const py::dict&, const std::string&, py::object, double>(), py::arg("cloud"),
           py::arg("templates"), py::arg("options") = py::dict(), py::arg("prior_cache") = std::string(), py::arg("progress") = py::none(),
           py::arg("time_limit") = 0.0)
      .def("next", &Reconstructor::next, py::arg("progress") = py::none())
      .def("accept", &Reconstructor::accept, py::arg("handle"))
      .def("reject", &Reconstructor::reject, py::arg("handle"))
      .def("solid", &Reconstructor::solid, py::arg("handle"), py::arg("progress") = py::none())
      .def("result", &Reconstructor::result)
      .def("run_all", &Reconstructor::run_all, py::arg("progress") = py::none())
      .def("write", &Reconstructor::write, py::arg("folder"), py::arg("report") = std::string());
}

}  // namespace infermod::python
