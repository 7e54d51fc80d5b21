#include "infermod/reconstruct/reconstruction.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <set>

#include "infermod/base/error.h"
#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/io/read_file.h"
#include "infermod/priors/prior_library.h"
#include "infermod/reconstruct/option_table.h"
#include "infermod/reconstruct/scene_loop.h"

namespace infermod {
namespace {

/// A template this much larger than the cloud is in other units: calibration would scan it at
/// the cloud's density, millions of points.
constexpr double kMaxTemplateToCloud = 100.0;

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_input(const ReconstructionInput& in) {
  INFERMOD_CHECK(in.cloud.size() > 0, "reconstruct: the point cloud " << (in.cloud_source.empty() ? "" : in.cloud_source + " ") << "is empty");
  validate_point_cloud(in.cloud, "point cloud");
  INFERMOD_CHECK(!in.templates.empty(), "reconstruct: the template list is empty");
  const double extent = (in.cloud.positions.colwise().maxCoeff() - in.cloud.positions.colwise().minCoeff()).norm();
  std::set<std::string> names;
  for (const auto& t : in.templates) {
    INFERMOD_CHECK(!t.name.empty(), "reconstruct: a template needs a name");
    INFERMOD_CHECK(names.insert(t.name).second, "reconstruct: the template name '" << t.name << "' is given twice");
    INFERMOD_CHECK(t.mesh.vertices.rows() > 0 && t.mesh.faces.rows() > 0, "template " << t.name << " has no faces; a mesh is needed");
    validate_mesh(t.mesh, ("template " + t.name).c_str());
    const double d = (t.mesh.vertices.colwise().maxCoeff() - t.mesh.vertices.colwise().minCoeff()).norm();
    INFERMOD_CHECK(d <= kMaxTemplateToCloud * std::max(extent, 1e-12),
                   "template " << t.name << " (diameter " << d << ") is more than 100 times larger than the cloud (extent " << extent
                               << "): check the units");
  }
}

TemplateSummary summary_of(const TemplateModel& m, const std::string& source, const Tolerances& start) {
  TemplateSummary t;
  t.name = m.name;
  t.source = source;
  t.start = start;
  t.calibrated_tol_root = m.tol_root, t.calibrated_tol_ring = m.tol_ring;
  t.calibration_seeds = m.calibration_seeds, t.calibration_matches = m.calibration_matches;
  t.priors = m.priors.size();
  t.priors_reused = m.priors_reused, t.winding_flipped = m.winding_flipped, t.holes_filled = m.holes_filled;
  t.delta = m.priors.delta, t.diameter = m.diameter, t.analysis_seconds = m.analysis_seconds;
  t.symmetries = m.priors.symmetries;
  return t;
}

}  // namespace

TemplateInput read_template(const std::string& name, const std::string& path) {
  return {name, read_mesh(path), std::filesystem::absolute(path).string()};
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
  ReconstructOptions asked;    // as given
  ReconstructOptions options;  // as run: the analysis seed and the noise resolved
  std::vector<TemplateModel> models;
  std::unique_ptr<SceneLoop> loop;
  std::string cache_problem;
  ReconstructTimings setup;
  bool normals_estimated = false;
  std::string orientation;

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
    }
    const bool analyzed_any = std::any_of(models.begin(), models.end(), [](const TemplateModel& m) { return !m.priors_reused; });
    if (!cache.empty() && analyzed_any) library.save(cache);
    setup.analysis = since(t);
  }

  void calibrate(double density, Progress& progress) {
    const auto t = Clock::now();
    progress.step(0.3, "calibrating tolerances");
    // Calibration scans the templates with the cloud's noise: it is measured once, here.
    options.prepare.noise = scene_noise(input.cloud, models, options.prepare, options.seed);
    calibrate_tolerances(models, density, options, progress);
    setup.calibration = since(t);
  }
};

Reconstruction::Reconstruction(ReconstructionInput input, const ReconstructOptions& options, Progress& progress)
    : state_(std::make_unique<State>()) {
  const auto t0 = Clock::now();
  State& s = *state_;
  check_options(options);
  check_input(input);
  s.input = std::move(input);
  s.asked = s.options = options;
  s.options.templates.analysis.seed = options.seed;  // one seed for the analysis and the search
  if (options.prepare.viewpoint) s.input.cloud.viewpoint = options.prepare.viewpoint;
  s.estimate_normals(progress);
  double density = 0.0;
  {
    const KdTree tree(s.input.cloud.positions);
    density = measure_cloud_density(s.input.cloud.positions, tree, s.options.seed);
  }
  s.prepare_templates(density, progress);
  s.calibrate(density, progress);
  progress.step(0.6, "indexing the cloud");
  s.loop = std::make_unique<SceneLoop>(s.input.cloud, s.models, s.options, progress);
  s.setup.total = since(t0);
}

Reconstruction::~Reconstruction() = default;

std::optional<ReconstructedObject> Reconstruction::next(Progress& progress) { return state_->loop->next(progress); }
void Reconstruction::accept(ReconstructedObject object) { state_->loop->accept(std::move(object)); }
void Reconstruction::reject(const ReconstructedObject& object) { state_->loop->reject(object); }
const std::vector<ReconstructedObject>& Reconstruction::kept() const { return state_->loop->kept(); }
const ReconstructOptions& Reconstruction::options() const { return state_->options; }

ObjectSolid Reconstruction::build_solid(const ReconstructedObject& object, Progress& progress) const {
  const State& s = *state_;
  return build_object_solid(s.models[static_cast<std::size_t>(object.model)], object.structure, object.pose, s.options.solid.object, progress);
}

void Reconstruction::build_solids(std::vector<ReconstructedObject>& objects, Progress& progress) const {
  infermod::build_solids(objects, state_->models, state_->options.solid.object, progress);
}

ReconstructResult Reconstruction::result() const {
  const State& s = *state_;
  ReconstructResult r = s.loop->result();
  for (std::size_t i = 0; i < s.models.size(); ++i) r.templates[i] = summary_of(s.models[i], s.input.templates[i].source, r.templates[i].start);
  r.cloud_source = s.input.cloud_source;
  r.cache_problem = s.cache_problem;
  r.stats.normals_estimated = s.normals_estimated;
  r.stats.normal_orientation = s.orientation;
  r.timings.normals = s.setup.normals, r.timings.analysis = s.setup.analysis, r.timings.calibration = s.setup.calibration;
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
