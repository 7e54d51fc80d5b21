#include "infermod/reconstruct/scene_loop.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "infermod/base/error.h"
#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/hypothesis_evaluation.h"
#include "infermod/reconstruct/point_pair_sweep.h"
#include "infermod/reconstruct/rival_challenge.h"
#include "infermod/reconstruct/turn_choice.h"
#include "infermod/reconstruct/scene_view.h"
#include "infermod/reconstruct/seed_search.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// The tree over the active points is rebuilt when a tenth of its points have left (stale
/// entries are skipped by the active test meanwhile).
constexpr double kActiveTreeKeptShare = 0.9;
/// Fewer points than this cannot be another object, whatever the templates.
constexpr std::int32_t kLeastActivePoints = 8;
/// ... nor fewer than this share of a fully seen patch of the smallest template ...
constexpr double kLeastPatchShare = 0.5;
/// ... nor, seen from several views, than this share of its surface at the cloud's density.
constexpr double kLeastSurfaceShare = 0.1;

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void check_inputs(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& options) {
  check_options(options);
  INFERMOD_CHECK(!models.empty(), "reconstruct: the template library is empty");
  INFERMOD_CHECK(!cloud.empty(), "reconstruct: the point cloud is empty");
  INFERMOD_CHECK(cloud.has_normals(), "reconstruct: the point cloud has no normals (estimate them first)");
  validate_point_cloud(cloud, "point cloud");
  const double extent = (cloud.positions.colwise().maxCoeff() - cloud.positions.colwise().minCoeff()).norm();
  for (const auto& m : models) {
    INFERMOD_CHECK(m.priors.size() > 0, "template " << m.name << " has no priors");
    INFERMOD_CHECK(m.priors.options.omega == models.front().priors.options.omega,
                   "templates " << models.front().name << " and " << m.name << " were analyzed with different omega");
    INFERMOD_CHECK(m.diameter <= 100.0 * std::max(extent, 1e-12), "template " << m.name << " (diameter " << m.diameter
                                                                              << ") is more than 100 times larger than the cloud (extent "
                                                                              << extent << "): check the units");
  }
}

std::vector<Tolerances> start_tolerances(const std::vector<TemplateModel>& models, const SearchStageOptions& o) {
  std::vector<Tolerances> start;
  for (const auto& m : models) {
    Tolerances t{m.tol_root, m.tol_ring};
    if (o.tol_root > 0.0) t.root = o.tol_root;
    if (o.tol_ring > 0.0) t.ring = o.tol_ring;
    INFERMOD_CHECK(t.root > 0.0 && t.ring > 0.0, "template " << m.name << " has no tolerances: give tol_root and tol_ring or run calibrate_tolerances");
    start.push_back(t);
  }
  return start;
}

RecognitionContext make_context(const std::vector<TemplateModel>& models, const ReconstructOptions& o, const PreparedCloud& p) {
  RecognitionContext c{models, o, hypothesis_options(o),
                       SignatureComparator(models.front().priors.options.omega, o.search.kappa, o.search.sign_flips, o.search.normal_weight),
                       {}, {}, smallest_delta(models)};
  // In a sparse cloud the nearest point to a right pose's surface sample is about a point spacing away.
  if (c.hypothesis.min_support_distance <= 0.0 && p.density > 0.0) c.hypothesis.min_support_distance = 1.0 / std::sqrt(p.density);
  c.hypothesis.min_support_distance = p.wide(c.hypothesis.min_support_distance);
  for (const auto& m : models) c.expected.push_back(p.density * kPi * m.priors.delta * m.priors.delta);
  return c;
}

/// The fewest active points worth searching: from one viewpoint an object can show as little
/// as the visibility test accepts (min_visible_coverage of min_visible_share of it).
std::int32_t least_active_points(const RecognitionContext& c, const PreparedCloud& p) {
  if (c.options.search.min_active_points > 0) return c.options.search.min_active_points;
  double smallest_patch = 1e300, smallest_surface = 1e300;
  for (std::size_t i = 0; i < c.models.size(); ++i) {
    smallest_patch = std::min(smallest_patch, std::min<double>(c.expected[i], c.models[i].priors.options.subsample_count));
    smallest_surface = std::min(smallest_surface, c.models[i].priors.area * p.density);
  }
  const VerifyStageOptions& v = c.options.verify;
  const double least_seen = p.visibility ? v.min_visible_share * v.min_visible_coverage : kLeastSurfaceShare;
  return std::max<std::int32_t>(kLeastActivePoints,
                                static_cast<std::int32_t>(std::max(kLeastPatchShare * smallest_patch, least_seen * smallest_surface)));
}

void build_pair_models(RecognitionContext& c) {
  c.pair_models.resize(c.models.size());
  tbb::parallel_for(std::size_t{0}, c.models.size(), [&](std::size_t m) {
    c.pair_models[m] = build_point_pair_model(c.models[m].dense, c.models[m].dense_normals, c.models[m].diameter, c.options.sweep.voting);
  });
}

}  // namespace

struct SceneLoop::State {
  const std::vector<TemplateModel>& models;
  ReconstructOptions options;
  PreparedCloud prepared;
  RecognitionContext context;
  SeedOctree octree;
  SeedSearch search;
  std::unique_ptr<KdTree> active_tree;  // over the active points only, so queries skip the removed ground and objects
  Indices active_ids;
  std::vector<ReconstructedObject> kept;
  std::vector<RejectedPlace> rejected;
  PointPairSweep sweep;
  std::int32_t min_active = 0;
  std::size_t initial_active = 0;
  bool done = false;
  ReconstructStats stats;
  ReconstructTimings timings;

  State(const PointCloud& cloud, const std::vector<TemplateModel>& m, const ReconstructOptions& o, Progress& progress)
      : models(m),
        options(o),
        prepared(prepare_cloud(cloud, m, o.prepare, o.seed, progress)),
        context(make_context(m, options, prepared)),
        octree(prepared.cloud.positions, SeedOctreeOptions{o.search.octree_leaf_deltas * context.min_delta}),
        search(start_tolerances(m, o.search), schedule_options(o), o.seed, m.size()) {}

  /// The search stage's options as the tolerance schedule uses them. An instance at another
  /// scale than its template matches the calibrated (scale 1) tolerances worse, and the
  /// leftover sweep votes at the listed scales only, so with estimate_scale the tolerances keep
  /// falling to the floor: the box scene at 1.2 finds its small box at x0.857 alone.
  static SearchStageOptions schedule_options(const ReconstructOptions& o) {
    SearchStageOptions s = o.search;
    if (o.structure.estimate_scale) s.idle_steps = 0;
    return s;
  }

  SceneView view() const {
    CloudView cv{prepared.cloud.positions, prepared.cloud.normals, *prepared.tree, octree.active_mask()};
    cv.visibility = prepared.visibility.get();
    if (active_tree) cv.active_tree = active_tree.get(), cv.active_ids = &active_ids;
    return {context, prepared, cv, kept, rejected};
  }

  void refresh_active_tree() {
    if (active_tree && static_cast<double>(octree.active_count()) > kActiveTreeKeptShare * static_cast<double>(active_ids.size())) return;
    active_ids.clear();
    const auto& mask = octree.active_mask();
    for (std::size_t i = 0; i < mask.size(); ++i)
      if (mask[i]) active_ids.push_back(static_cast<std::int32_t>(i));
    if (active_ids.empty()) return active_tree.reset();
    Points p(static_cast<Eigen::Index>(active_ids.size()), 3);
    for (std::size_t k = 0; k < active_ids.size(); ++k) p.row(static_cast<Eigen::Index>(k)) = prepared.cloud.positions.row(active_ids[k]);
    active_tree = std::make_unique<KdTree>(p);
  }

  std::optional<ReconstructedObject> handed_out(std::optional<ReconstructedObject> obj) const {
    if (!obj) return obj;
    obj->tolerance_factor = search.factor();
    obj->fit_rms = fit_rms(view().cloud, models[static_cast<std::size_t>(obj->model)], obj->pose, obj->removed_points);
    obj->removed_points = prepared.thinning.to_input(obj->removed_points);
    return obj;
  }

  void stop(const char* reason) { done = true, stats.stop_reason = reason; }

  /// Which starts of a batch go on to the walk. Beyond the dissertation: many seeds on one
  /// object that is not a template converge, after the coarse ICP, to the same wrong pose, and
  /// the walk, the object ICP and the verification from there would fail again. A start that
  /// repeats a failed one (since the cloud last changed) or an earlier start of the batch is
  /// skipped; the comparison runs in batch order, so the choice does not depend on threads.
  std::vector<char> walks_to_run(const std::vector<Hypothesis>& batch, const std::vector<StartPose>& starts) const {
    std::vector<char> walk(batch.size(), 0);
    for (std::size_t k = 0; k < batch.size(); ++k) {
      if (!starts[k].ok) continue;
      bool repeat = search.repeats_failed_start(batch[k], starts[k].pose, models);
      const TemplateModel& m = models[static_cast<std::size_t>(batch[k].model)];
      for (std::size_t e = 0; e < k && !repeat && !batch[k].voted; ++e)
        repeat = walk[e] && batch[e].model == batch[k].model && starts[e].pose.scale == starts[k].pose.scale &&
                 search.same_start(m, batch[k].scale, starts[e].pose, starts[k].pose);
      walk[k] = !repeat;
    }
    return walk;
  }

  /// Tries the pending hypotheses a batch at a time in parallel on the current cloud, and
  /// returns the first batch's best object; the batch's other objects go back to the front of
  /// the queue (once the object is kept the cloud changes, and their results would be stale).
  std::optional<ReconstructedObject> try_pending(Progress& progress) {
    while (search.has_pending()) {
      // Between batches, before one is taken from the queue, so a cancelled run loses no hypothesis.
      if (progress.cancelled()) throw Cancelled();
      const std::vector<Hypothesis> batch = search.next_pending(octree, models, stats);
      const auto t0 = Clock::now();
      const SceneView scene = view();
      std::vector<StartPose> starts(batch.size());
      tbb::parallel_for(std::size_t{0}, batch.size(), [&](std::size_t k) { starts[k] = start_pose(scene, batch[k]); });
      const std::vector<char> walk = walks_to_run(batch, starts);
      std::vector<Attempt> attempts(batch.size());
      tbb::parallel_for(std::size_t{0}, batch.size(), [&](std::size_t k) {
        if (walk[k]) attempts[k] = finish_hypothesis(scene, batch[k], starts[k]);
      });
      timings.structure += since(t0);
      // The object explaining the most cloud points first; ties go to the earlier seed.
      std::size_t best = batch.size();
      for (std::size_t k = 0; k < batch.size(); ++k) {
        if (starts[k].ok && !walk[k]) {
          ++stats.repeats;
          search.failed(batch[k]);
          continue;
        }
        count_outcome(attempts[k].outcome, stats);
        if (attempts[k].outcome != Outcome::Kept) search.failed(batch[k]);
        if (walk[k] && attempts[k].outcome != Outcome::Kept) search.failed_from(batch[k], starts[k].pose);
        if (attempts[k].outcome == Outcome::Kept &&
            (best == batch.size() || attempts[k].object->verification.explained > attempts[best].object->verification.explained))
          best = k;
      }
      if (best == batch.size()) continue;
      for (std::size_t r = batch.size(); r-- > 0;)
        if (r != best && attempts[r].outcome == Outcome::Kept) search.requeue_front(batch[r]);
      const auto tc = Clock::now();
      ReconstructedObject winner = polished(scene, choose_turn(scene, challenge(scene, std::move(*attempts[best].object))));
      stats.turns += winner.turned;
      timings.challenge += since(tc);
      return winner;
    }
    return std::nullopt;
  }

  /// One batch of seeds (Algorithm 2): their hypotheses join the queue, and the points their
  /// patches examined count as tried (the dissertation marks selected points; a seed's patch
  /// selects its neighborhood).
  void search_batch(const Indices& seeds, Progress& progress) {
    const auto ts = Clock::now();
    std::vector<std::vector<Hypothesis>> found(seeds.size());
    const SceneView scene = view();
    const std::vector<Tolerances> tolerances = search.current();
    tbb::parallel_for(std::size_t{0}, seeds.size(), [&](std::size_t k) {
      found[k] = search_hypotheses(scene.cloud, models, tolerances, seeds[k], context.expected, context.comparator, context.hypothesis);
    });
    stats.seeds += seeds.size();
    const auto tried = static_cast<float>(options.search.tried_radius_fraction * context.min_delta);
    for (const std::int32_t seed : seeds) octree.mark_tried(prepared.tree->radius(prepared.cloud.positions.row(seed).transpose(), tried));
    search.queue(std::move(found), stats);
    timings.search += since(ts);
    const double explained = 1.0 - static_cast<double>(octree.active_count()) / std::max<double>(1.0, initial_active);
    std::ostringstream msg;
    msg << "searching: " << kept.size() << " objects, " << octree.active_count() << " points left, tolerance x" << search.factor();
    const double floor = options.search.tolerance_floor;
    progress.step(std::clamp(0.5 * explained + 0.5 * (1.0 - search.factor()) / (1.0 - floor + 1e-12), 0.0, 0.99), msg.str());
  }

  /// Relaxes the tolerances one step; the search ends below the floor.
  void step_tolerances() {
    search.step(octree, stats);
    if (search.exhausted()) stop(search.end_reason());
  }

  bool at_object_limit() const {
    return options.search.max_objects > 0 && static_cast<std::int32_t>(kept.size()) >= options.search.max_objects;
  }

  std::optional<ReconstructedObject> sweep_next(Progress& progress) {
    const auto ts = Clock::now();
    if (!sweep.started()) {
      if (context.pair_models.empty()) build_pair_models(context);
      sweep.start(view(), min_active);
    }
    auto obj = sweep.next(view(), min_active, stats, progress);
    timings.sweep += since(ts);
    return obj;
  }
};

SceneLoop::SceneLoop(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& options,
                     Progress& progress) {
  const auto t0 = Clock::now();
  check_inputs(cloud, models, options);
  state_ = std::make_unique<State>(cloud, models, options, progress);
  State& s = *state_;
  const PreparedCloud& p = s.prepared;
  s.octree.remove(p.ground);
  s.octree.remove(p.oblique);
  INFERMOD_CHECK(s.octree.active_count() > 0, "reconstruct: the floor plane holds every point of the cloud ("
                                                  << p.thinning.to_input(p.ground).size()
                                                  << "); none is left to recognize objects in (--ground off keeps the plane)");
  s.refresh_active_tree();
  s.initial_active = s.octree.active_count();
  s.min_active = least_active_points(s.context, p);
  if (options.compete.point_pairs > 0) build_pair_models(s.context);
  s.stats.recognition_points = p.cloud.size();
  s.stats.noise = p.noise;
  s.stats.noise_allowed = p.noise_allowed;
  s.stats.ground_spread = p.ground_spread();
  s.stats.sparse_normals = p.sparse_normals;
  s.stats.viewpoint = p.visibility != nullptr;
  s.stats.ground_points = p.thinning.to_input(p.ground).size();
  s.timings.ground = p.ground_seconds;
  s.timings.total = since(t0);
  s.timings.prepare = s.timings.total - s.timings.ground;
}

SceneLoop::~SceneLoop() = default;

std::optional<ReconstructedObject> SceneLoop::next(Progress& progress) {
  State& s = *state_;
  const auto t0 = Clock::now();
  struct Timer {
    State& s;
    Clock::time_point t0;
    ~Timer() { s.timings.total += since(t0); }
  } timer{s, t0};
  while (!s.done) {
    if (s.at_object_limit()) {
      s.stop("max_objects reached");
      break;
    }
    if (static_cast<std::int32_t>(s.octree.active_count()) < s.min_active) {
      s.stop("too few points left");
      break;
    }
    if (auto obj = s.try_pending(progress)) return s.handed_out(std::move(obj));
    Indices seeds;
    if (s.search.should_step(s.octree) || !s.search.next_seeds(s.octree, seeds)) {
      s.step_tolerances();
      continue;
    }
    s.search_batch(seeds, progress);
  }
  if (s.options.sweep.enabled && !s.at_object_limit())
    if (auto obj = s.sweep_next(progress)) return s.handed_out(std::move(obj));
  return std::nullopt;
}

void SceneLoop::accept(ReconstructedObject object) {
  State& s = *state_;
  s.octree.remove(s.prepared.thinning.to_recognition(object.removed_points));
  s.refresh_active_tree();
  s.search.cloud_changed();
  s.kept.push_back(std::move(object));
}

void SceneLoop::reject(const ReconstructedObject& object) {
  State& s = *state_;
  s.rejected.push_back({object.model, box_center(s.models[static_cast<std::size_t>(object.model)], object.pose)});
  ++s.stats.rejected;
}

const std::vector<ReconstructedObject>& SceneLoop::kept() const { return state_->kept; }
const ReconstructStats& SceneLoop::stats() const { return state_->stats; }

ReconstructResult SceneLoop::result() const {
  const State& s = *state_;
  ReconstructResult r;
  r.objects = s.kept;
  r.ground = s.prepared.thinning.to_input(s.prepared.ground);
  const auto& mask = s.octree.active_mask();
  Indices left;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) left.push_back(static_cast<std::int32_t>(i));
  r.leftover = s.prepared.thinning.to_input(left);
  for (std::size_t i = 0; i < s.models.size(); ++i) {
    TemplateSummary t;
    t.name = s.models[i].name;
    t.start = s.search.start()[i];
    r.templates.push_back(t);
  }
  r.cloud_density = s.prepared.density;
  r.stats = s.stats;
  r.timings = s.timings;
  return r;
}

ReconstructResult run_scene_loop(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& options,
                                 Progress& progress) {
  SceneLoop loop(cloud, models, options, progress);
  while (auto obj = loop.next(progress)) loop.accept(std::move(*obj));
  ReconstructResult r = loop.result();
  if (options.solid.build) {
    const auto t0 = Clock::now();
    build_solids(r.objects, models, options.solid.object, progress);
    r.timings.solids = since(t0);
    r.timings.total += r.timings.solids;
  }
  return r;
}

}  // namespace infermod
