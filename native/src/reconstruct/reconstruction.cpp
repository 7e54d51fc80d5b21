#include "infermod/reconstruct/reconstruction.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>

#include "infermod/base/deadline_progress.h"
#include "infermod/base/error.h"
#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/geometry/bounds.h"
#include "infermod/geometry/remove_degenerate_faces.h"
#include "infermod/io/read_file.h"
#include "io/detail/file_bytes.h"
#include "infermod/priors/prior_library.h"
#include "infermod/reconstruct/calibration_cache.h"
#include "infermod/reconstruct/option_table.h"
#include "infermod/reconstruct/point_template.h"
#include "infermod/reconstruct/scene_loop.h"
#include "infermod/reconstruct/template_units.h"

namespace infermod {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_input(const ReconstructionInput& in) {
  INFERMOD_CHECK(in.cloud.size() > 0, "reconstruct: the point cloud " << (in.cloud_source.empty() ? "" : in.cloud_source + " ") << "is empty");
  validate_point_cloud(in.cloud, "point cloud");
  INFERMOD_CHECK(bounding_box(in.cloud.positions).diagonal() > 0.0,
                 "reconstruct: the point cloud " << (in.cloud_source.empty() ? "" : in.cloud_source + " ")
                     << (in.cloud.size() == 1 ? "has one point" : "has " + std::to_string(in.cloud.size()) + " points, all at the same place")
                     << ": there is no surface in it to recognize objects on");
  INFERMOD_CHECK(!in.templates.empty(), "reconstruct: the template list is empty");
  std::set<std::string> names;
  for (const auto& t : in.templates) {
    INFERMOD_CHECK(!t.name.empty(), "reconstruct: a template needs a name");
    INFERMOD_CHECK(names.insert(t.name).second, "reconstruct: the template name '" << t.name << "' is given twice");
    if (t.units != "auto") parse_template_units(t.units);
    if (t.mesh.faces.rows() == 0) {
      INFERMOD_CHECK(static_cast<std::size_t>(t.mesh.vertices.rows()) >= kMinTemplatePoints,
                     "template " << t.name << " is a point cloud of " << t.mesh.vertices.rows() << " points; at least "
                                 << kMinTemplatePoints << " are needed to mesh it (or give a mesh)");
      continue;
    }
    validate_mesh(t.mesh, ("template " + t.name).c_str());
  }
  // The same mesh under two names would compete with itself for every object, and which name
  // an object gets would be a coin toss.
  for (std::size_t a = 0; a < in.templates.size(); ++a)
    for (std::size_t b = a + 1; b < in.templates.size(); ++b) {
      const Mesh& x = in.templates[a].mesh;
      const Mesh& y = in.templates[b].mesh;
      INFERMOD_CHECK(!(x.vertices.rows() == y.vertices.rows() && x.faces.rows() == y.faces.rows() && x.vertices == y.vertices &&
                       x.faces == y.faces && in.templates[a].units == in.templates[b].units),
                     "reconstruct: templates " << in.templates[a].name << " and " << in.templates[b].name
                                               << " are the same mesh; give each template once");
    }
}

/// A template all in one plane (one triangle, a flat polygon) has no shape its patches could be
/// told apart by; said before any analysis or calibration is paid for.
void check_not_flat(const TemplateInput& t) {
  const Eigen::RowVector3d mean = t.mesh.vertices.cast<double>().colwise().mean();
  const Eigen::MatrixXd centered = t.mesh.vertices.cast<double>().rowwise() - mean;
  const Eigen::Matrix3d scatter = centered.transpose() * centered;
  const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter, Eigen::EigenvaluesOnly).eigenvalues();
  // Relative to its largest spread, a plane's thickness is float rounding; a sheet of paper's is 1e-4.
  INFERMOD_CHECK(spread[2] > 0.0 && std::sqrt(std::max(spread[0], 0.0)) > 1e-5 * std::sqrt(spread[2]),
                 "template " << t.name << " is flat (its " << t.mesh.vertices.rows() << " vertices lie in one plane"
                             << (t.mesh.faces.rows() == 1 ? ", one triangle" : "") << "): a flat template has no shape to recognize it by; give a solid object");
}

TemplateSummary summary_of(const TemplateModel& m, const std::string& source, const Tolerances& start) {
  TemplateSummary t;
  t.name = m.name;
  t.source = source;
  t.start = start;
  t.calibrated_tol_root = m.tol_root, t.calibrated_tol_ring = m.tol_ring;
  t.calibration_seeds = m.calibration_seeds, t.calibration_matches = m.calibration_matches;
  t.calibration_cached = m.calibration_cached;
  t.priors = m.priors.size();
  t.priors_reused = m.priors_reused, t.winding_flipped = m.winding_flipped, t.holes_filled = m.holes_filled;
  t.delta = m.priors.delta, t.diameter = m.diameter, t.analysis_seconds = m.analysis_seconds;
  t.symmetries = m.priors.symmetries;
  return t;
}

const char* to_string(UnitSource s) {
  switch (s) {
    case UnitSource::Given: return "given";
    case UnitSource::Same: return "same";
    case UnitSource::Size: return "size";
  }
  return "?";
}

}  // namespace

TemplateInput read_template(const std::string& name, const std::string& path, const std::string& units) {
  TemplateInput t;
  t.name = name;
  t.source = std::filesystem::absolute(path).string();
  t.units = units;
  if (detail::lower_extension(path) == "obj") {
    t.mesh = read_mesh(path);
    return t;
  }
  CloudFile file = read_point_cloud(path);
  t.mesh.vertices = std::move(file.cloud.positions);
  t.mesh.faces = std::move(file.faces);
  if (t.mesh.faces.rows() > 0) {
    t.mesh.vertex_normals = std::move(file.cloud.normals);
  } else {
    t.normals = std::move(file.cloud.normals);
    t.viewpoint = file.cloud.viewpoint;
  }
  return t;
}

ReconstructionInput read_reconstruction_input(const std::string& cloud_path,
                                              const std::vector<std::pair<std::string, std::string>>& templates) {
  ReconstructionInput in;
  in.cloud = read_point_cloud(cloud_path).cloud;
  in.cloud_source = std::filesystem::absolute(cloud_path).string();
  for (const auto& [name, path] : templates) {
    for (const auto& t : in.templates) INFERMOD_CHECK(t.name != name, "reconstruct: the template name '" << name << "' is given twice");
    in.templates.push_back(read_template(name, path));
  }
  return in;
}

struct Reconstruction::State {
  ReconstructionInput input;
  std::vector<TemplateUnits> units;        // per template: file units -> cloud units
  std::vector<std::size_t> from_points;    // per template: points it was meshed from (0: a mesh)
  std::vector<std::shared_ptr<const Mesh>> point_meshes;
  std::vector<std::string> notes;
  ReconstructOptions asked;    // as given
  ReconstructOptions options;  // as run: the analysis seed and the noise resolved
  std::vector<TemplateModel> models;
  std::unique_ptr<SceneLoop> loop;
  std::string cache_problem;
  ReconstructTimings setup;
  bool normals_estimated = false;
  std::string orientation;
  double time_limit = 0.0;
  Deadline deadline;
  // Seconds of the limit the setup and the search have used so far. Only time inside the core
  // counts: a caller that stops between objects (Step Mode waiting for the user's decision)
  // does not spend the limit.
  double used = 0.0;
  bool timed_out = false;
  bool not_a_surface = false;  // nothing is searched
  double calibration_work = 0.0;  // seconds of calibration the calibration cache could not save

  void estimate_normals(Progress& progress) {
    if (input.cloud.has_normals()) return;
    const auto t = Clock::now();
    orientation = to_string(estimate_oriented_normals(input.cloud, options.prepare.normal_neighbors, progress));
    normals_estimated = true;
    setup.normals = since(t);
  }

  /// Algorithm 1 for every template, through the prior cache when there is one.
  void prepare_templates(double density, Progress& progress) {
    const auto t = Clock::now();
    const std::string& cache = input.priors_cache;
    PriorLibrary library;
    if (!cache.empty() && std::filesystem::exists(cache)) library = PriorLibrary::load_or_empty(cache, &cache_problem);
    for (std::size_t i = 0; i < input.templates.size(); ++i) {
      TemplateInput& ti = input.templates[i];
      progress.step(0.3 * static_cast<double>(i) / static_cast<double>(input.templates.size()), "analyzing template " + ti.name);
      models.push_back(prepare_template(ti.name, ti.mesh, options.templates, cache.empty() ? nullptr : &library, progress, density));
      INFERMOD_CHECK(models.back().priors.size() > 0, "template " << ti.name << ": its analysis (Algorithm 1) found no patches to recognize it by; "
                                                                  << "it is too small or too plain for templates.* as set");
      const std::string problem = faces_solid_problem(models.back());
      if (options.solid.build && options.solid.object.mesh == SolidMesh::Faces && !problem.empty())
        notes.push_back(problem + ", so its solids are rebuilt from the placed patches' samples instead of its faces");
    }
    const bool analyzed_any = std::any_of(models.begin(), models.end(), [](const TemplateModel& m) { return !m.priors_reused; });
    if (!cache.empty() && analyzed_any) {
      // The cache is a convenience: a folder that cannot be written costs the next run the
      // analysis again, not this run its result.
      try {
        library.save(cache);
      } catch (const Error& e) {
        note_cache_problem(std::string("not saved: ") + e.what());
      }
    }
    setup.analysis = since(t);
  }

  /// Zero-area faces out (their vertices would stretch the box that sizes the template), with a note.
  void drop_degenerate_faces(TemplateInput& t) {
    DegenerateFaceRemoval clean = remove_degenerate_faces(t.mesh);
    if (clean.faces_removed == 0) return;
    INFERMOD_CHECK(clean.mesh.faces.rows() > 0,
                   "template " << t.name << ": all " << t.mesh.faces.rows() << " of its faces have zero area; it has no surface to recognize");
    notes.push_back("template " + t.name + ": " + std::to_string(clean.faces_removed) + " zero-area faces removed" +
                    (clean.vertices_removed ? " with the " + std::to_string(clean.vertices_removed) + " vertices only they used" : ""));
    t.mesh = std::move(clean.mesh);
  }

  /// Point-cloud templates meshed, every template brought to the cloud's units.
  void condition_templates(double density, Progress& progress) {
    const double extent = bounding_box(input.cloud.positions).diagonal();
    const double spacing = density > 0.0 ? 1.0 / std::sqrt(density) : 0.0;
    for (TemplateInput& t : input.templates) {
      std::size_t points = 0;
      std::shared_ptr<const Mesh> made;
      if (t.mesh.faces.rows() == 0) {
        progress.step(0.0, "meshing point template " + t.name);
        PointCloud pc;
        pc.positions = t.mesh.vertices;
        pc.normals = t.normals;
        pc.viewpoint = t.viewpoint;
        points = pc.size();
        t.mesh = mesh_point_template(t.name, std::move(pc), progress);
        made = std::make_shared<const Mesh>(t.mesh);
        notes.push_back("template " + t.name + ": a point cloud of " + std::to_string(points) + " points, meshed (" +
                        std::to_string(t.mesh.faces.rows()) + " faces)");
      }
      if (points == 0) drop_degenerate_faces(t);
      check_not_flat(t);
      const double d = bounding_box(t.mesh.vertices).diagonal();
      const TemplateUnits u = t.units == "auto" ? template_units_from_size(t.name, d, extent, spacing) : parse_template_units(t.units);
      INFERMOD_CHECK(u.source != UnitSource::Given || d * u.scale <= 100.0 * extent,
                     "template " << t.name << " with units " << t.units << " is " << d * u.scale << " across, more than 100 times the cloud's extent "
                                 << extent << ": check the units");
      if (u.source != UnitSource::Same) notes.push_back(describe_template_units(t.name, u, d, extent));
      if (u.scale != 1.0) t.mesh.vertices *= static_cast<float>(u.scale);
      units.push_back(u);
      from_points.push_back(points);
      point_meshes.push_back(made);
    }
  }

  /// Poses as reported (template file -> cloud) and as the loop keeps them (cloud units -> cloud).
  ReconstructedObject reported(ReconstructedObject o) const {
    o.pose.scale *= units[static_cast<std::size_t>(o.model)].scale;
    return o;
  }
  ReconstructedObject internal(ReconstructedObject o) const {
    o.pose.scale /= units[static_cast<std::size_t>(o.model)].scale;
    return o;
  }

  /// Points that fill a volume leave no surface to recognize on: calibration would find no
  /// correct seed and the noise pass would fill every neighborhood (docs/robustness.md).
  void give_up_on_a_volume(const SceneNoise& noise) {
    not_a_surface = true;
    // The loop is still built, for the result's ground and leftover points; it needs tolerances.
    for (TemplateModel& m : models) m.tol_root = m.tol_ring = options.calibrate.fallback_tolerance;
    std::ostringstream note;
    note << std::setprecision(3) << "the cloud is not a surface at the templates' scale: its points spread " << noise.spread << " off their local planes in balls "
         << noise.reach << " wide, and the spread grew with every wider ball, as points filling a volume do; nothing was searched"
         << " (--set prepare.noise=0 searches anyway)";
    notes.push_back(note.str());
  }

  /// calibrate_tolerances for the models the calibration cache (beside the prior library) lacks.
  void calibrate_through_cache(double density, Progress& progress) {
    const std::string path = input.priors_cache.empty() ? "" : calibration_cache_path(input.priors_cache);
    std::string problem;
    CalibrationCache cache = path.empty() ? CalibrationCache{} : CalibrationCache::load_or_empty(path, &problem);
    note_cache_problem(problem);
    const std::vector<std::uint64_t> keys = calibration_keys(models, density, options);
    for (std::size_t i = 0; i < models.size(); ++i)
      if (const CalibratedTolerances* t = cache.find(keys[i])) apply_calibration(models[i], *t);
    if (std::all_of(models.begin(), models.end(), [](const TemplateModel& m) { return m.calibration_cached; })) return;
    const auto t = Clock::now();
    calibrate_tolerances(models, density, options, progress);
    calibration_work = since(t);
    if (path.empty()) return;
    for (std::size_t i = 0; i < models.size(); ++i)
      if (!models[i].calibration_cached) cache.add(keys[i], calibrated_tolerances(models[i]));
    try {
      cache.save(path);
    } catch (const Error& e) {
      note_cache_problem(std::string("calibration not saved: ") + e.what());
    }
  }

  /// The caches are a convenience: what kept one from being read or written is reported, not thrown.
  void note_cache_problem(const std::string& problem) {
    if (!problem.empty()) cache_problem += (cache_problem.empty() ? "" : "; ") + problem;
  }

  void calibrate(double density, Progress& progress) {
    const auto t = Clock::now();
    progress.step(0.3, "calibrating tolerances");
    // Calibration scans the templates with the cloud's noise: it is measured once, here.
    const SceneNoise noise = scene_noise(input.cloud, models, options.prepare, options.seed);
    options.prepare.noise = noise.sigma;
    if (!noise.surface)
      give_up_on_a_volume(noise);
    else
      calibrate_through_cache(density, progress);
    for (const TemplateModel& m : models)
      if (!not_a_surface && m.calibration_matches < options.calibrate.min_matches)
        notes.push_back("template " + m.name + ": calibration found " + std::to_string(m.calibration_matches) + " correct of " +
                        std::to_string(m.calibration_seeds) + " seeds on its own scan (needs " + std::to_string(options.calibrate.min_matches) +
                        "); its tolerances fell back to calibrate.fallback_tolerance " + option_text(get_option(options, "calibrate.fallback_tolerance")));
    setup.calibration = since(t);
  }
};

Reconstruction::Reconstruction(ReconstructionInput input, const ReconstructOptions& options, Progress& caller)
    : state_(std::make_unique<State>()) {
  const auto t0 = Clock::now();
  State& s = *state_;
  s.time_limit = input.time_limit;
  s.deadline = deadline_after(input.time_limit);
  DeadlineProgress progress(caller, s.deadline);
  try {
    setup(std::move(input), options, progress);
  } catch (const Cancelled&) {
    INFERMOD_CHECK(!progress.expired(), "reconstruct: the time limit of " << s.time_limit << " s ran out during the setup ("
                                            << progress.last_message() << "), before the search began; allow more time or give a smaller cloud");
    throw;
  }
  s.setup.total = since(t0);
  s.used = s.setup.total;
}

void Reconstruction::setup(ReconstructionInput input, const ReconstructOptions& options, Progress& progress) {
  State& s = *state_;
  check_options(options);
  check_input(input);
  s.input = std::move(input);
  s.asked = s.options = options;
  s.options.templates.analysis.seed = options.seed;  // one seed for the analysis and the search
  if (options.prepare.viewpoint) s.input.cloud.viewpoint = options.prepare.viewpoint;
  if (!s.input.cloud.viewpoint && options.prepare.use_viewpoint && in_sensor_frame(s.input.cloud.positions)) {
    // A camera frame without a recorded viewpoint (a depth camera's PLY, a laser view) has its
    // sensor at the origin; what the sensor could see is the strongest test a single view has
    // against false finds (docs/reconstruct.md).
    s.input.cloud.viewpoint = Eigen::Vector3f::Zero();
    s.notes.push_back("the cloud lies in front of the origin as one sensor view does: judged from a viewpoint at the origin (--no-viewpoint turns this off)");
  }
  double density = 0.0;
  {
    const KdTree tree(s.input.cloud.positions);
    density = measure_cloud_density(s.input.cloud.positions, tree, s.options.seed);
  }
  s.condition_templates(density, progress);
  s.estimate_normals(progress);
  s.prepare_templates(density, progress);
  s.calibrate(density, progress);
  progress.step(0.6, "indexing the cloud");
  s.loop = std::make_unique<SceneLoop>(s.input.cloud, s.models, s.options, progress);
}

Reconstruction::~Reconstruction() = default;

std::optional<ReconstructedObject> Reconstruction::next(Progress& caller) {
  State& s = *state_;
  if (s.timed_out || s.not_a_surface) return std::nullopt;
  const auto t0 = Clock::now();
  // The rest of the limit from now (a deadline of 0 s would mean none: a used-up limit gets 1 ns).
  DeadlineProgress progress(caller, s.time_limit > 0.0 ? deadline_after(std::max(s.time_limit - s.used, 1e-9)) : Deadline());
  struct Spent {
    State& s;
    Clock::time_point t0;
    ~Spent() { s.used += since(t0); }
  } spent{s, t0};
  std::optional<ReconstructedObject> o;
  try {
    o = s.loop->next(progress);
  } catch (const Cancelled&) {
    if (!progress.expired()) throw;
    // The loop stopped between two pieces of work; what it kept is whole, the rest is left unsearched.
    s.timed_out = true;
    std::ostringstream note;
    note << "stopped at the time limit of " << s.time_limit << " s while " << progress.last_message() << ": " << s.loop->kept().size()
         << " objects found so far are kept, the rest of the cloud was not searched to the end";
    s.notes.push_back(note.str());
    return std::nullopt;
  }
  if (o) o = s.reported(std::move(*o));
  return o;
}
void Reconstruction::accept(ReconstructedObject object) { state_->loop->accept(state_->internal(std::move(object))); }
void Reconstruction::reject(const ReconstructedObject& object) { state_->loop->reject(state_->internal(object)); }
std::vector<ReconstructedObject> Reconstruction::kept() const {
  std::vector<ReconstructedObject> out;
  for (const ReconstructedObject& o : state_->loop->kept()) out.push_back(state_->reported(o));
  return out;
}
const ReconstructOptions& Reconstruction::options() const { return state_->options; }

ObjectSolid Reconstruction::build_solid(const ReconstructedObject& object, Progress& progress) const {
  const State& s = *state_;
  const ReconstructedObject o = s.internal(object);
  return build_object_solid(s.models[static_cast<std::size_t>(o.model)], o.structure, o.pose, s.options.solid.object, progress);
}

void Reconstruction::build_solids(std::vector<ReconstructedObject>& objects, Progress& progress) const {
  for (ReconstructedObject& o : objects) o = state_->internal(std::move(o));
  infermod::build_solids(objects, state_->models, state_->options.solid.object, progress);
  for (ReconstructedObject& o : objects) o = state_->reported(std::move(o));
}

ReconstructResult Reconstruction::result() const {
  const State& s = *state_;
  ReconstructResult r = s.loop->result();
  for (ReconstructedObject& o : r.objects) o = s.reported(std::move(o));
  for (std::size_t i = 0; i < s.models.size(); ++i) {
    TemplateSummary& t = r.templates[i];
    t = summary_of(s.models[i], s.input.templates[i].source, t.start);
    t.unit_scale = s.units[i].scale, t.units = to_string(s.units[i].source);
    t.from_points = s.from_points[i], t.point_mesh = s.point_meshes[i];
  }
  r.notes = s.notes;
  if (s.timed_out) r.stats.stop_reason = "time limit reached";
  if (s.not_a_surface) r.stats.stop_reason = "not a surface";
  r.cloud_source = s.input.cloud_source;
  r.cache_problem = s.cache_problem;
  r.stats.normals_estimated = s.normals_estimated;
  r.stats.normal_orientation = s.orientation;
  r.timings.normals = s.setup.normals, r.timings.analysis = s.setup.analysis, r.timings.calibration = s.setup.calibration;
  for (const TemplateModel& m : s.models) r.timings.first_run += m.priors_reused ? 0.0 : m.analysis_seconds;
  r.timings.first_run += s.calibration_work;
  // The loop's own total started with its setup, which the setup's total includes.
  r.timings.total += s.setup.total - r.timings.prepare - r.timings.ground;
  r.preset = s.options.preset;
  const ReconstructOptions base = reconstruct_preset(s.asked.preset);
  for (const std::string& key : changed_options(s.asked, base)) r.changed_options.emplace_back(key, option_text(get_option(s.asked, key)));
  return r;
}

ReconstructResult reconstruct(ReconstructionInput input, const ReconstructOptions& options, Progress& progress) {
  Reconstruction run(std::move(input), options, progress);
  while (auto obj = run.next(progress)) run.accept(std::move(*obj));
  ReconstructResult r = run.result();
  if (options.solid.build) {
    const auto t0 = Clock::now();
    run.build_solids(r.objects, progress);
    r.timings.solids = since(t0);
    r.timings.total += r.timings.solids;
  }
  return r;
}

}  // namespace infermod
