#include "infermod/recognize/reconstruct_scene.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <iterator>
#include <sstream>
#include <unordered_map>

#include "infermod/base/random.h"
#include "infermod/cloud/estimate_adaptive_normals.h"
#include "infermod/cloud/estimate_noise.h"
#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/cloud/project_to_local_planes.h"
#include "infermod/cloud/voxel_downsample.h"
#include "infermod/base/error.h"
#include "infermod/recognize/pose_polish.h"
#include "infermod/recognize/seed_octree.h"
#include "infermod/recognize/visibility_map.h"

namespace infermod {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// How many indices two index lists share.
std::size_t shared_points(Indices a, Indices b) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  Indices both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  return both.size();
}

PointsD prior_rows(const PointsD& all, const TemplatePriors& p, std::int32_t i) {
  const auto a = p.subsample_offsets[static_cast<std::size_t>(i)], b = p.subsample_offsets[static_cast<std::size_t>(i) + 1];
  return all.middleRows(a, b - a);
}

void validate_options(const ReconstructOptions& o) {
  INFERMOD_CHECK(o.kappa > 0.0, "kappa must be > 0, got " << o.kappa);
  INFERMOD_CHECK(o.hypothesis.ring >= 0 && o.hypothesis.ring <= 8, "ring size must be in 0..8, got " << o.hypothesis.ring);
  INFERMOD_CHECK(o.hypothesis.alpha_degrees > 0.0 && o.hypothesis.alpha_degrees <= 180.0, "alpha must be in (0, 180] degrees");
  INFERMOD_CHECK(!o.hypothesis.scales.empty(), "at least one scale is needed");
  for (const double s : o.hypothesis.scales) INFERMOD_CHECK(s > 0.0 && std::isfinite(s), "scales must be > 0, got " << s);
  INFERMOD_CHECK(o.tol_root >= 0.0 && o.tol_ring >= 0.0, "tolerances must be >= 0 (0 = calibrated)");
  INFERMOD_CHECK(o.tolerance_step > 0.0 && o.tolerance_step < 1.0, "tolerance_step must be in (0, 1), got " << o.tolerance_step);
  INFERMOD_CHECK(o.tried_fraction > 0.0 && o.tried_fraction <= 1.0, "tried_fraction must be in (0, 1]");
  INFERMOD_CHECK(o.tolerance_floor > 0.0 && o.tolerance_floor <= 1.0, "tolerance_floor must be in (0, 1]");
  INFERMOD_CHECK(o.seeds_per_batch >= 1, "seeds_per_batch must be >= 1");
  INFERMOD_CHECK(o.icp_distance_fraction > 0.0 && o.icp_initial_fraction > 0.0, "ICP distance fractions must be > 0");
  INFERMOD_CHECK(o.structure.min_sample_fraction > 0.0 && o.structure.min_sample_fraction <= 1.0, "min_sample_fraction must be in (0, 1]");
  INFERMOD_CHECK(o.min_coverage >= 0.0 && o.min_coverage <= 1.0, "min_coverage must be in [0, 1]");
  INFERMOD_CHECK(o.coarse_icp_samples >= 1 && o.voted_icp_samples >= 1, "coarse_icp_samples and voted_icp_samples must be >= 1");
  INFERMOD_CHECK(o.repeat_distance_fraction >= 0.0 && o.repeat_angle_degrees >= 0.0, "repeat_distance_fraction and repeat_angle_degrees must be >= 0");
  INFERMOD_CHECK(o.root_support_fraction >= 0.0, "root_support_fraction must be >= 0");
  INFERMOD_CHECK(std::isfinite(o.noise), "noise must be finite (< 0 = measured), got " << o.noise);
  INFERMOD_CHECK(o.sweep_small_cluster_points >= 0 && o.sweep_small_cluster_poses >= 1, "sweep_small_cluster_points must be >= 0 and sweep_small_cluster_poses >= 1");
  INFERMOD_CHECK(o.min_visible_coverage >= 0.0 && o.min_visible_coverage <= 1.0 && o.min_visible_share >= 0.0 && o.min_visible_share <= 1.0 &&
                     o.max_seen_through >= 0.0 && o.max_seen_through <= 1.0,
                 "min_visible_coverage, min_visible_share and max_seen_through must be in [0, 1]");
  INFERMOD_CHECK(o.sparse_normal_points >= 0.0, "sparse_normal_points must be >= 0, got " << o.sparse_normal_points);
  INFERMOD_CHECK(o.max_below_ground >= 0.0 && o.max_below_ground <= 1.0, "max_below_ground must be in [0, 1], got " << o.max_below_ground);
  INFERMOD_CHECK(o.below_ground_depth_fraction >= 0.0, "below_ground_depth_fraction must be >= 0, got " << o.below_ground_depth_fraction);
  INFERMOD_CHECK(o.sweep_pool_share >= 0.0 && o.sweep_pool_share <= 1.0, "sweep_pool_share must be in [0, 1], got " << o.sweep_pool_share);
  INFERMOD_CHECK(o.noise_floor_fraction >= 0.0 && o.noise_distance_sigmas >= 0.0 && o.noise_normal_sigmas > 0.0,
                 "noise_floor_fraction and noise_distance_sigmas must be >= 0, noise_normal_sigmas > 0");
}

// Normals over a wider neighborhood, for a noisy cloud: PCA over every point within radius,
// signed like the given normals around each point (those face the scanner).
Points smoothed_normals(const PointCloud& cloud, double radius) {
  NormalEstimationOptions ne;
  ne.radius = radius;
  return orient_normals_like(cloud.positions, estimate_normals(cloud.positions, ne), cloud.normals);
}

}  // namespace

double measure_cloud_density(const Points& positions, const KdTree& tree, std::uint64_t seed) {
  const auto n = static_cast<std::int32_t>(positions.rows());
  if (n < 9) return 0.0;
  Rng rng(seed);
  const int k = 8;
  std::vector<double> d;
  Indices idx;
  std::vector<float> d2;
  for (int s = 0; s < std::min(n, 2000); ++s) {
    const auto i = static_cast<std::int32_t>(rng.uniform() * n);
    tree.knn(positions.row(i).transpose(), k + 1, idx, d2);
    const double r2 = d2.back();
    if (r2 > 0.0) d.push_back(k / (3.14159265358979323846 * r2));
  }
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

namespace {

/// The smallest support radius of a non-empty library: the finest scale recognition looks at.
double smallest_delta(const std::vector<TemplateModel>& models) {
  double d = models.front().priors.delta;
  for (const auto& m : models) d = std::min(d, m.priors.delta);
  return d;
}

/// Points per unit area above which max_patch_points thins a cloud (0 = never).
double thinning_target(const std::vector<TemplateModel>& models, const ReconstructOptions& o) {
  if (o.max_patch_points <= 0.0 || models.empty()) return 0.0;
  const double min_delta = smallest_delta(models);
  return o.max_patch_points / (3.14159265358979323846 * min_delta * min_delta);
}

}  // namespace

double scene_noise(const PointCloud& cloud, const std::vector<TemplateModel>& models, const ReconstructOptions& o) {
  if (o.noise >= 0.0) return o.noise;
  INFERMOD_CHECK(!models.empty(), "scene_noise: no templates");
  const double min_delta = smallest_delta(models);
  if (cloud.size() < 100) return 0.0;
  NoiseEstimationOptions no;
  no.radius = min_delta;
  no.seed = o.seed;
  const double sigma = estimate_noise(cloud.positions, no).sigma;
  return sigma >= o.noise_floor_fraction * min_delta ? sigma : 0.0;
}

double prepare_noisy_cloud(PointCloud& cloud, double sigma, const ReconstructOptions& o) {
  INFERMOD_CHECK(sigma > 0.0 && std::isfinite(sigma), "prepare_noisy_cloud: sigma must be > 0, got " << sigma);
  INFERMOD_CHECK(cloud.has_normals(), "prepare_noisy_cloud: the cloud needs (oriented) normals");
  cloud.normals = smoothed_normals(cloud, o.noise_normal_sigmas * sigma);
  if (o.noise_smoothing_sigmas <= 0.0) return sigma;
  cloud.positions = project_to_local_planes(cloud.positions, cloud.normals, o.noise_smoothing_sigmas * sigma);
  const double left = o.noise_after_smoothing * sigma;
  cloud.normals = smoothed_normals(cloud, o.noise_normal_sigmas * left);
  return left;
}

bool renormal_sparse_cloud(PointCloud& cloud, double cloud_density, const std::vector<TemplateModel>& models, const ReconstructOptions& o) {
  INFERMOD_CHECK(!models.empty(), "renormal_sparse_cloud: no templates");
  if (o.sparse_normal_points <= 0.0 || cloud.size() < 16 || !cloud.has_normals()) return false;
  const double min_delta = smallest_delta(models);
  if (cloud_density * 3.14159265358979323846 * min_delta * min_delta >= o.sparse_normal_points) return false;
  cloud.normals = orient_normals_like(cloud.positions, estimate_adaptive_normals(cloud.positions), cloud.normals);
  return true;
}

double recognition_density(double cloud_density, const std::vector<TemplateModel>& models, const ReconstructOptions& options) {
  const double target = thinning_target(models, options);
  return target > 0.0 && cloud_density > 1.5 * target ? target : cloud_density;
}

struct SceneReconstructor::Impl {
  const std::vector<TemplateModel>& models;
  ReconstructOptions o;
  PointCloud cloud;
  std::unique_ptr<KdTree> tree;
  std::unique_ptr<SeedOctree> octree;
  // Beyond the dissertation: a second tree over the active points only, so that ICP and patch
  // queries do not wade through the removed ground and objects. Rebuilt when a tenth of its
  // points have left (stale entries are skipped by the active test).
  std::unique_ptr<KdTree> active_tree;
  Indices active_ids;

  void refresh_active_tree() {
    const std::size_t now = octree->active_count();
    if (active_tree && static_cast<double>(now) > 0.9 * static_cast<double>(active_ids.size())) return;
    active_ids.clear();
    const auto& mask = octree->active_mask();
    for (std::size_t i = 0; i < mask.size(); ++i)
      if (mask[i]) active_ids.push_back(static_cast<std::int32_t>(i));
    if (active_ids.empty()) return active_tree.reset();
    Points p(static_cast<Eigen::Index>(active_ids.size()), 3);
    for (std::size_t k = 0; k < active_ids.size(); ++k) p.row(static_cast<Eigen::Index>(k)) = cloud.positions.row(active_ids[k]);
    active_tree = std::make_unique<KdTree>(p);
  }
  SignatureComparator comparator;
  std::vector<Tolerances> start;
  double factor = 1.0;
  std::vector<double> expected;  // per model, points in a fully seen patch at unit scale
  double density = 0.0;
  std::int32_t min_active = 0;
  double min_delta = 0.0;
  double noise = 0.0;  // sigma of the position noise the tests allow for (after prepare_noisy_cloud)
  /// A distance test's length, never below noise_distance_sigmas sigmas of the noise.
  double wide(double length) const { return std::max(length, o.noise_distance_sigmas * noise); }
  std::vector<ReconstructedObject> kept;
  std::vector<std::pair<std::int32_t, Eigen::Vector3d>> rejected;
  std::deque<Hypothesis> pending;
  Indices round;
  std::size_t round_pos = 0;
  std::uint64_t round_counter = 0;
  bool done = false;
  Indices ground;
  /// The removed ground plane, its normal towards the side the objects are on (when removed).
  std::optional<DominantPlane> ground_plane;
  ReconstructStats stats;
  ReconstructTimings timings;
  std::size_t initial_active = 0;
  // Thinning: per input point its recognition point, and per recognition point its input
  // points (member_offsets into members); empty when the cloud was used as given.
  Indices voxel_of, members;
  std::vector<std::int32_t> member_offsets;

  Indices to_input(const Indices& internal) const {
    if (voxel_of.empty()) return internal;
    Indices out;
    for (const std::int32_t r : internal)
      for (auto k = member_offsets[static_cast<std::size_t>(r)]; k < member_offsets[static_cast<std::size_t>(r) + 1]; ++k)
        out.push_back(members[static_cast<std::size_t>(k)]);
    std::sort(out.begin(), out.end());
    return out;
  }

  Indices to_internal(const Indices& input) const {
    if (voxel_of.empty()) return input;
    Indices out;
    for (const std::int32_t i : input) {
      INFERMOD_CHECK(i >= 0 && static_cast<std::size_t>(i) < voxel_of.size(), "reconstruct: point index " << i << " is out of range");
      out.push_back(voxel_of[static_cast<std::size_t>(i)]);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  std::optional<ReconstructedObject> handed_out(std::optional<ReconstructedObject> obj) const {
    if (obj) obj->removed_points = to_input(obj->removed_points);
    return obj;
  }

  // The sweep (after the patch search): pair tables per template, clusters still to search.
  bool sweep_started = false;
  std::vector<PointPairModel> pair_models;
  std::deque<Indices> sweep_clusters;
  /// Once the pooled pass is queued: per point, the piece (linked cluster) it was in then.
  std::vector<std::int32_t> pool_piece;
  std::vector<Hypothesis> sweep_runners_up;  ///< voted poses that also passed in the last pass, best first
  // Starting poses of patch hypotheses that failed since the last object was kept, per template.
  std::vector<std::vector<Hypothesis>> failed_starts;

  bool repeats_failure(const Hypothesis& h) const {
    if (o.repeat_distance_fraction <= 0.0 || h.voted) return false;
    const TemplateModel& m = models[static_cast<std::size_t>(h.model)];
    const Eigen::Vector3d box_center = 0.5 * (m.box_min + m.box_max);
    const Eigen::Vector3d c = h.root_to_cloud.apply(box_center);
    const double reach = o.repeat_distance_fraction * m.diameter * h.scale;
    for (const Hypothesis& f : failed_starts[static_cast<std::size_t>(h.model)])
      if (f.scale == h.scale && (f.root_to_cloud.apply(box_center) - c).norm() < reach &&
          rotation_angle_degrees(f.root_to_cloud.rotation, h.root_to_cloud.rotation) < o.repeat_angle_degrees)
        return true;
    return false;
  }

  Impl(const std::vector<TemplateModel>& m, const ReconstructOptions& opt)
      : models(m), o(opt), comparator(m.front().priors.options.omega, opt.kappa, opt.sign_flips, opt.normal_weight) {}

  std::unique_ptr<VisibilityMap> visibility;  // with one known viewpoint only

  CloudView view() const {
    CloudView v{cloud.positions, cloud.normals, *tree, octree->active_mask()};
    v.visibility = visibility.get();
    if (active_tree) v.active_tree = active_tree.get(), v.active_ids = &active_ids;
    return v;
  }

  std::vector<Tolerances> current() const {
    std::vector<Tolerances> t = start;
    for (auto& x : t) x.root *= factor, x.ring *= factor;
    return t;
  }

  void step_tolerance() {
    factor *= 1.0 - o.tolerance_step;
    ++stats.tolerance_steps;
    stats.final_tolerance_factor = factor;
    octree->reset_tried();
    round.clear();
    round_pos = 0;
    pending.clear();
    if (factor < o.tolerance_floor) {
      done = true;
      stats.stop_reason = "tolerance floor reached";
    }
  }

  bool near_known(std::int32_t model, const Eigen::Vector3d& center, double diameter) const {
    const double lim = o.duplicate_fraction * diameter;
    for (const auto& k : kept)
      if (k.model == model && (k.pose.apply(0.5 * (models[static_cast<std::size_t>(model)].box_min + models[static_cast<std::size_t>(model)].box_max)) - center).norm() < lim)
        return true;
    for (const auto& r : rejected)
      if (r.first == model && (r.second - center).norm() < lim) return true;
    return false;
  }

  /// True when more than max_overlap_fraction of the posed template's surface samples lie inside
  /// an object already kept (inside: behind the nearest surface sample of the kept template,
  /// deeper than inside_depth): two solids cannot share space.
  bool overlaps_kept(const TemplateModel& model, const Similarity& pose) const {
    const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / 200);
    const Eigen::Vector3d center = pose.apply(0.5 * (model.box_min + model.box_max));
    const double radius = 0.5 * model.diameter * pose.scale;
    Indices nn;
    std::vector<float> d2;
    for (const auto& k : kept) {
      const TemplateModel& km = models[static_cast<std::size_t>(k.model)];
      const Eigen::Vector3d kc = k.pose.apply(0.5 * (km.box_min + km.box_max));
      if ((kc - center).norm() > radius + 0.5 * km.diameter * k.pose.scale) continue;
      const Similarity inv = k.pose.inverse();
      const double depth = wide(o.inside_depth_fraction * km.priors.delta);
      int tested = 0, inside = 0;
      for (Eigen::Index i = 0; i < model.dense.rows(); i += step) {
        ++tested;
        const Eigen::Vector3d q = inv.apply(pose.apply(model.dense.row(i).transpose()));
        if ((q.array() < km.box_min.array()).any() || (q.array() > km.box_max.array()).any()) continue;
        km.dense_tree->knn(q.cast<float>(), 1, nn, d2);
        if ((q - km.dense.row(nn[0]).transpose()).dot(km.dense_normals.row(nn[0]).transpose()) < -depth) ++inside;
      }
      if (inside > o.max_overlap_fraction * tested) return true;
    }
    return false;
  }

  enum class Outcome { Kept, StructureFailed, VerificationFailed, Duplicate };
  struct Attempt {
    Outcome outcome = Outcome::VerificationFailed;
    std::optional<ReconstructedObject> object;
  };

  VerificationOptions verification_options(double delta) const {
    VerificationOptions vo;
    vo.fit_distance = wide(o.verify_distance_fraction * delta);
    vo.inside_depth = wide(o.inside_depth_fraction * delta);
    vo.shell_distance = o.purity_shell_fraction > 0.0 ? wide(o.purity_shell_fraction * delta) : 0.0;
    // A point stands for 1 / density of surface: a disc of radius 0.56 / sqrt(density).
    vo.cover_radius = density > 0.0 ? 0.56 / std::sqrt(density) : 0.0;
    return vo;
  }

  /// Coverage of the whole template, or (with a viewpoint) of what the scanner could have seen
  /// of it; fraction scales both limits (the check before the walk is looser).
  bool covers(const Verification& v, double fraction) const {
    if (v.coverage >= fraction * o.min_coverage) return true;
    return v.visibility_tested > 0 && v.visible >= o.min_visible_share * v.visibility_tested &&
           v.visible_coverage() >= fraction * o.min_visible_coverage;
  }

  bool passes(const Verification& v) const {
    if (v.visibility_tested > 0 && v.seen_through > o.max_seen_through * v.visible) return false;
    return covers(v, 1.0) && v.purity() >= o.min_purity && v.violations <= o.max_violation_ratio * v.explained;
  }

  /// Points the ground plane's normal to the side holding most of the other points.
  void orient_ground_plane() {
    DominantPlane& g = *ground_plane;
    std::vector<std::uint8_t> on(static_cast<std::size_t>(cloud.size()), 0);
    for (const std::int32_t i : ground) on[static_cast<std::size_t>(i)] = 1;
    std::size_t above = 0, below = 0;
    for (Eigen::Index i = 0; i < cloud.positions.rows(); ++i) {
      if (on[static_cast<std::size_t>(i)]) continue;
      (g.normal.dot(cloud.positions.row(i).transpose().cast<double>()) + g.offset >= 0.0 ? above : below) += 1;
    }
    if (below > above) g.normal = -g.normal, g.offset = -g.offset;
  }

  /// Whether more than max_below_ground of the posed template's samples lie deeper than
  /// below_ground_depth_fraction x delta below the removed ground plane.
  bool sinks_into_ground(const TemplateModel& model, const Similarity& pose, double delta) const {
    if (!ground_plane || o.max_below_ground >= 1.0 || model.dense.rows() == 0) return false;
    const double depth = wide(o.below_ground_depth_fraction * delta);
    const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / 500);
    std::size_t tested = 0, under = 0;
    for (Eigen::Index j = 0; j < model.dense.rows(); j += step, ++tested)
      under += ground_plane->normal.dot(pose.apply(model.dense.row(j).transpose())) + ground_plane->offset < -depth;
    return static_cast<double>(under) > o.max_below_ground * static_cast<double>(tested);
  }

  Indices removed_points(const TemplateModel& model, const Similarity& pose, double delta) const {
    RemovalOptions ro = o.removal;
    if (ro.margin <= 0.0) ro.margin = wide(o.removal_fraction * delta);
    if (ro.distance <= 0.0) ro.distance = wide(o.removal_fraction * delta);
    return points_to_remove(view(), model, pose, ro);
  }

  /// The object about to be proposed, slid along its axes while that accounts for its region
  /// better (pose_polish.h); its verification and points follow the new pose.
  ReconstructedObject polished(ReconstructedObject obj) const {
    if (o.polish_steps.empty()) return obj;
    const TemplateModel& model = models[static_cast<std::size_t>(obj.model)];
    const double delta = model.priors.delta * obj.pose.scale;
    PosePolishOptions pp;
    for (const double f : o.polish_steps) pp.steps.push_back(f * delta);
    const PolishedPose p = polish_pose(view(), model, obj.pose, verification_options(delta), pp);
    if (p.moves == 0 || !passes(p.verification)) return obj;
    // The walk's patches move with the object (the solid is built from them).
    Similarity move = p.pose.compose(obj.pose.inverse());
    for (auto& t : obj.structure.transforms) t = move.compose(t);
    obj.pose = p.pose;
    obj.verification = p.verification;
    obj.removed_points = removed_points(model, p.pose, delta);
    return obj;
  }

  /// Counts a failed attempt in the stats by why it failed.
  void tally(Outcome outcome) {
    switch (outcome) {
      case Outcome::StructureFailed: ++stats.structure_failures; break;
      case Outcome::VerificationFailed: ++stats.verification_failures; break;
      case Outcome::Duplicate: ++stats.duplicates; break;
      case Outcome::Kept: break;
    }
  }

  /// Where a hypothesis's walk would start: the root fit, the whole-template ICP and the
  /// checks before the walk (ok false when one fails). quality is the quick verification's
  /// (-inf when the precheck is off).
  struct Start {
    bool ok = false;
    Similarity pose;
    double support = 0.0;
    double quality = -1e300;
  };

  Start start_pose(const Hypothesis& h, double beat_quality = -1e301) const {
    Start st;
    const TemplateModel& model = models[static_cast<std::size_t>(h.model)];
    const TemplatePriors& p = model.priors;
    const double delta = p.delta * h.scale;
    const CloudView cv = view();
    StructureOptions so = o.structure;
    so.icp.max_distance = wide(o.icp_distance_fraction * delta);
    so.icp.initial_max_distance = wide(o.icp_initial_fraction * delta);
    // Algorithm 2, lines 20-21: fit the root (Eq. 3.10) and refine it.
    // A voted pose is already a whole-object pose: fitting one patch first would only let it drift.
    const Similarity root_fit = h.voted ? h.root_to_cloud
                                        : icp_refine(cv, prior_rows(p.subsamples, p, h.root), prior_rows(p.subsample_normals, p, h.root),
                                                     h.root_to_cloud, so.icp).transform;
    // Beyond the dissertation: the whole template is pulled onto the cloud from the root's
    // alignment before the walk (a coarse subset of its dense samples, coarse-to-fine gates),
    // so the walk starts from the object's pose rather than one patch's, and a pose the cloud
    // does not support is dropped before the walk is paid for.
    IcpOptions coarse = so.icp;
    coarse.iterations = o.coarse_icp_iterations;
    coarse.initial_iterations = o.coarse_icp_iterations / 2;
    Similarity start = root_fit;
    const double support_radius = o.hypothesis.support_distance(delta);
    // The root's alignment must already be near something the cloud holds (a loose test: twice
    // the radius, few samples) before the whole-template ICP is paid for.
    if (o.coarse_icp_iterations > 0 && o.root_support_fraction > 0.0 && !h.voted &&
        pose_support(cv, model, root_fit, 2.0 * support_radius, 60).fraction() < o.root_support_fraction * o.min_object_support)
      return st;
    if (o.coarse_icp_iterations > 0) {
      const int samples = h.voted ? o.voted_icp_samples : o.coarse_icp_samples;
      const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / std::max(1, samples));
      PointsD sub(model.dense.rows() / step, 3), subn(model.dense.rows() / step, 3);
      for (Eigen::Index k = 0; k < sub.rows(); ++k) sub.row(k) = model.dense.row(k * step), subn.row(k) = model.dense_normals.row(k * step);
      start = icp_refine(cv, sub, subn, start, coarse).transform;
    }
    const double support = pose_support(cv, model, start, support_radius).fraction();
    if (support < o.min_object_support) return st;
    const VerificationOptions vo = verification_options(delta);
    // Beyond the dissertation: the coarse pose is verified before the walk is paid for. A pose
    // far below the acceptance tests, or (in the competition) one that cannot beat the
    // incumbent, is dropped here.
    if (o.precheck_fraction > 0.0 || beat_quality > -1e300) {
      VerificationOptions quick = vo;
      quick.stride = o.precheck_stride;
      const Verification pre = verify_object(cv, model, start, quick);
      if (!covers(pre, o.precheck_fraction) || pre.purity() < o.precheck_fraction * o.min_purity) return st;
      if (beat_quality > -1e300 && pre.quality() < beat_quality - (1.0 - o.precheck_fraction) * std::abs(beat_quality)) return st;
      st.quality = pre.quality();
    }
    st.ok = true, st.pose = start, st.support = support;
    return st;
  }

  Attempt try_hypothesis(const Hypothesis& h, double beat_quality = -1e301) const {
    const Start st = start_pose(h, beat_quality);
    return st.ok ? finish_hypothesis(h, st) : Attempt{};
  }

  /// The walk (Algorithm 3), the object's pose and its verification from a start.
  Attempt finish_hypothesis(const Hypothesis& h, const Start& st) const {
    Attempt at;
    const TemplateModel& model = models[static_cast<std::size_t>(h.model)];
    const double delta = model.priors.delta * h.scale;
    const CloudView cv = view();
    StructureOptions so = o.structure;
    so.icp.max_distance = wide(o.icp_distance_fraction * delta);
    PatchQuery q;
    q.radius = delta;
    q.alpha_degrees = o.hypothesis.alpha_degrees;
    q.min_points = o.hypothesis.min_points;
    const Similarity& start = st.pose;
    const double support = st.support;
    const double support_radius = o.hypothesis.support_distance(delta);
    const VerificationOptions vo = verification_options(delta);
    so.icp.iterations = o.patch_icp_iterations;
    so.icp.initial_max_distance = 0.0;
    StructureResult s = recognize_structure(cv, model, h.root, start, q,
                                            expected[static_cast<std::size_t>(h.model)] * h.scale * h.scale, comparator, so);
    if (s.failed && !h.voted) { at.outcome = Outcome::StructureFailed; return at; }
    if (!h.voted && s.fitted < o.min_fitted_patches) return at;
    ObjectPoseOptions po;
    po.estimate_scale = o.estimate_scale;
    po.icp = so.icp;
    po.icp.iterations = o.object_icp_iterations;
    po.icp.initial_max_distance = wide(o.icp_initial_fraction * delta);
    po.icp.initial_iterations = o.object_icp_iterations / 3;
    ObjectPose pose = estimate_object_pose(cv, model, s, h.scale, po);
    // The walk's patch centers can pull the pose off when few patches had data; keep the
    // coarse pose when the cloud supports it better.
    if (pose_support(cv, model, pose.pose, support_radius).fraction() < support) pose.pose = start;
    const Eigen::Vector3d center = pose.pose.apply(0.5 * (model.box_min + model.box_max));
    if (near_known(h.model, center, model.diameter * pose.pose.scale)) { at.outcome = Outcome::Duplicate; return at; }
    if (overlaps_kept(model, pose.pose)) { at.outcome = Outcome::Duplicate; return at; }
    if (sinks_into_ground(model, pose.pose, delta)) return at;
    const Verification v = verify_object(cv, model, pose.pose, vo);
    if (!passes(v)) return at;
    ReconstructedObject obj;
    obj.model = h.model;
    obj.template_name = model.name;
    obj.pose = pose.pose;
    const int evidence = s.fitted + s.contradicted;
    obj.score = s.mean_similarity * (evidence > 0 ? static_cast<double>(s.fitted) / evidence : 0.0);
    obj.root_score = h.root_score;
    obj.ring_score = h.ring_score;
    obj.patches_fitted = s.fitted;
    obj.patches_inferred = s.inferred + static_cast<std::int32_t>(std::count(s.state.begin(), s.state.end(), NodeState::Unvisited));
    obj.patches_contradicted = s.contradicted;
    obj.verification = v;
    obj.removed_points = removed_points(model, pose.pose, delta);
    obj.structure = std::move(s);
    at.outcome = Outcome::Kept;
    at.object = std::move(obj);
    return at;
  }

  /// Whether rival candidates are ranked by quality times coverage (rank_noisy_by_coverage).
  bool by_coverage() const { return o.rank_noisy_by_coverage && noise > 0.0; }
  double rank(const Verification& v) const { return by_coverage() ? v.quality() * v.coverage : v.quality(); }

  /// Local competition (beyond the dissertation): before an object is proposed, every template
  /// gets hypotheses from seeds spread over the points the object explains, and a rival that
  /// accounts for the same place better (rank(): Verification::quality, times coverage in a
  /// noisy cloud) replaces it. Similar templates (a box and a notched box) are told apart by
  /// which explains the data there, not by which seed happened to come first.
  ReconstructedObject challenge(ReconstructedObject best) const {
    if (o.challenge_seeds <= 0 && o.challenge_point_pairs <= 0) return best;
    const Indices& pts = best.removed_points;
    if (pts.empty()) return best;
    Indices seeds;
    if (o.challenge_seeds > 0) {
      const std::size_t step = std::max<std::size_t>(1, pts.size() / static_cast<std::size_t>(o.challenge_seeds));
      for (std::size_t k = 0; k < pts.size(); k += step) seeds.push_back(pts[k]);
    }
    const CloudView cv = view();
    std::vector<Tolerances> loose(models.size(), Tolerances{1e-12, 0.0});
    std::vector<std::vector<Hypothesis>> found(seeds.size());
    HypothesisOptions ho = o.hypothesis;
    ho.roots_per_seed = static_cast<int>(models.size());
    tbb::parallel_for(std::size_t{0}, seeds.size(), [&](std::size_t k) {
      found[k] = search_hypotheses(cv, models, loose, seeds[k], expected, comparator, ho);
    });
    // The best-supported hypothesis per rival template.
    std::vector<const Hypothesis*> rival(models.size(), nullptr);
    for (const auto& f : found)
      for (const auto& h : f)
        if (h.model != best.model && (!rival[static_cast<std::size_t>(h.model)] || h.support > rival[static_cast<std::size_t>(h.model)]->support))
          rival[static_cast<std::size_t>(h.model)] = &h;
    std::vector<Hypothesis> tries;
    for (const auto* h : rival)
      if (h) tries.push_back(*h);
    // Point-pair rivals too: every template votes among the active points around the
    // candidate (its best poses do not depend on a seed patch holding enough points). The
    // candidate's own template takes part: a box matched to the wrong one of its faces, or
    // turned a quarter about its normal, is replaced by its own better pose.
    if (o.challenge_point_pairs > 0 && !pair_models.empty()) {
      const TemplateModel& cm = models[static_cast<std::size_t>(best.model)];
      const Eigen::Vector3d c = best.pose.apply(0.5 * (cm.box_min + cm.box_max));
      std::vector<std::vector<PoseVote>> votes(models.size());
      PointPairOptions pp = o.point_pairs;
      pp.max_poses = o.challenge_point_pairs;
      pp.max_reference_points = o.challenge_reference_points;
      tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t m) {
        // A larger rival votes among the points its own size would cover: a small candidate
        // on a big box's face sees only a flat patch, which fits the box anywhere on that face.
        const double radius = 0.5 * std::max(cm.diameter * best.pose.scale, models[m].diameter);
        Indices around;
        for (const std::int32_t i : cv.candidates_within(c.cast<float>(), static_cast<float>(radius)))
          if (octree->is_active(i)) around.push_back(i);
        votes[m] = vote_poses(pair_models[m], cloud.positions, cloud.normals, around, pp);
      });
      for (std::size_t m = 0; m < models.size(); ++m)
        for (const PoseVote& v : votes[m]) tries.push_back(voted_hypothesis(static_cast<std::int32_t>(m), v));
    }
    std::vector<Attempt> attempts(tries.size());
    const double incumbent = 1.1 * best.verification.quality();
    tbb::parallel_for(std::size_t{0}, tries.size(), [&](std::size_t k) { attempts[k] = try_hypothesis(tries[k], incumbent); });
    const TemplateModel& bm = models[static_cast<std::size_t>(best.model)];
    const Eigen::Vector3d center = best.pose.apply(0.5 * (bm.box_min + bm.box_max));
    for (auto& a : attempts) {
      if (a.outcome != Outcome::Kept) continue;
      const TemplateModel& am = models[static_cast<std::size_t>(a.object->model)];
      // Another place, unless the rival takes most of the incumbent's points (a small
      // template laid over part of a larger object sits far from that object's center).
      const Eigen::Vector3d c = a.object->pose.apply(0.5 * (am.box_min + am.box_max));
      if ((c - center).norm() > 0.2 * std::max(bm.diameter, am.diameter) &&
          shared_points(best.removed_points, a.object->removed_points) < 0.5 * static_cast<double>(best.removed_points.size()))
        continue;
      const bool better = by_coverage() ? rank(a.object->verification) > 1.1 * rank(best.verification)
                                        : a.object->verification.quality() > 1.1 * best.verification.quality() &&
                                              a.object->verification.explained_in_box > best.verification.explained_in_box;
      if (better) best = std::move(*a.object);
    }
    return best;
  }

  /// The prior whose patch center lies nearest to a template-coordinate point: the root the
  /// structure walk starts from for a voted pose.
  static std::int32_t nearest_prior(const TemplateModel& model, const Eigen::Vector3d& x) {
    std::int32_t best = 0;
    double best_d = 1e300;
    for (std::size_t i = 0; i < model.priors.frames.size(); ++i) {
      const double d = (model.priors.frames[i].center - x).squaredNorm();
      if (d < best_d) best_d = d, best = static_cast<std::int32_t>(i);
    }
    return best;
  }

  /// A voted pose as a hypothesis, rooted at the prior nearest its winning reference point.
  Hypothesis voted_hypothesis(std::int32_t m, const PoseVote& v) const {
    Hypothesis h;
    h.seed = v.reference, h.model = m, h.scale = 1.0, h.root_to_cloud = v.pose, h.voted = true;
    h.root = nearest_prior(models[static_cast<std::size_t>(m)], v.pose.unapply(cloud.positions.row(v.reference).cast<double>().transpose()));
    return h;
  }

  /// Clusters of active points, linked when closer than sweep_link_spacings mean spacings,
  /// largest first; clusters smaller than min_active are dropped.
  std::deque<Indices> active_clusters() const {
    std::vector<Indices> found;
    for (Indices& c : linked_pieces())
      if (static_cast<std::int32_t>(c.size()) >= min_active) found.push_back(std::move(c));
    std::stable_sort(found.begin(), found.end(), [](const Indices& a, const Indices& b) { return a.size() > b.size(); });
    return {std::make_move_iterator(found.begin()), std::make_move_iterator(found.end())};
  }

  /// Every cluster of active points linked closer than sweep_link_spacings mean spacings, in
  /// the order of their first point.
  std::vector<Indices> linked_pieces() const {
    const auto& mask = octree->active_mask();
    const double spacing = density > 0.0 ? 1.0 / std::sqrt(density) : 0.25 * min_delta;
    const auto link = static_cast<float>(o.sweep_link_spacings * spacing);
    const CloudView cv = view();
    std::vector<std::uint8_t> seen(mask.size(), 0);
    std::vector<Indices> found;
    for (std::size_t i = 0; i < mask.size(); ++i) {
      if (!mask[i] || seen[i]) continue;
      Indices members{static_cast<std::int32_t>(i)};
      seen[i] = 1;
      for (std::size_t k = 0; k < members.size(); ++k)
        for (const std::int32_t j : cv.candidates_within(cloud.positions.row(members[k]).transpose(), link))
          if (mask[static_cast<std::size_t>(j)] && !seen[static_cast<std::size_t>(j)]) seen[static_cast<std::size_t>(j)] = 1, members.push_back(j);
      found.push_back(std::move(members));
    }
    return found;
  }

  /// Queues the pooled pass (sweep_pool): every active point in one cluster, each point's piece
  /// remembered so that candidates can be told to span two pieces.
  bool queue_pooled_pass() {
    if (!o.sweep_pool || !pool_piece.empty()) return false;
    pool_piece.assign(static_cast<std::size_t>(cloud.size()), -1);
    Indices all;
    const std::vector<Indices> pieces = linked_pieces();
    for (std::size_t p = 0; p < pieces.size(); ++p)
      for (const std::int32_t i : pieces[p]) pool_piece[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(p), all.push_back(i);
    if (pieces.size() < 2 || static_cast<std::int32_t>(all.size()) < min_active) return false;
    std::sort(all.begin(), all.end());
    sweep_clusters.push_back(std::move(all));
    return true;
  }

  /// In the pooled pass: whether the object explains sweep_pool_share of its points in each of
  /// at least two pieces.
  bool spans_pieces(const ReconstructedObject& obj) const {
    if (pool_piece.empty()) return true;
    std::unordered_map<std::int32_t, std::size_t> in_piece;
    for (const std::int32_t i : obj.removed_points)
      if (const std::int32_t p = pool_piece[static_cast<std::size_t>(i)]; p >= 0) ++in_piece[p];
    const double least = o.sweep_pool_share * static_cast<double>(obj.removed_points.size());
    int large = 0;
    for (const auto& [piece, count] : in_piece)
      if (static_cast<double>(count) >= least) ++large;
    return large >= 2;
  }

  void build_pair_models() {
    pair_models.resize(models.size());
    tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t m) {
      pair_models[m] = build_point_pair_model(models[m].dense, models[m].dense_normals, models[m].diameter, o.point_pairs);
    });
  }

  void start_sweep() {
    sweep_started = true;
    if (pair_models.empty()) build_pair_models();
    sweep_clusters = active_clusters();
  }

  /// The sweep: every template votes for poses among the first cluster's active points; each
  /// voted pose is tried as a hypothesis rooted at the prior nearest its winning reference
  /// point, and the candidate whose verification scores best is returned. A cluster that
  /// yields nothing leaves the queue; one that yields an object is searched again for more.
  std::optional<ReconstructedObject> sweep_next(Progress& progress) {
    // A pass over a cluster that holds several objects yields several; the runners-up are
    // tried again on the changed cloud first, before the cluster is voted on again.
    if (!sweep_runners_up.empty()) {
      std::vector<Hypothesis> tries = std::move(sweep_runners_up);
      sweep_runners_up.clear();
      if (auto best = best_voted(tries)) return best;
    }
    while (!sweep_clusters.empty() || queue_pooled_pass()) {
      Indices pts;
      for (const std::int32_t i : sweep_clusters.front())
        if (octree->is_active(i)) pts.push_back(i);
      if (static_cast<std::int32_t>(pts.size()) < min_active) {
        sweep_clusters.pop_front();
        continue;
      }
      ++stats.sweep_clusters;
      progress.step(0.99, "point-pair sweep: " + std::to_string(kept.size()) + " objects, cluster of " + std::to_string(pts.size()) +
                              " points, " + std::to_string(sweep_clusters.size() - 1) + " more clusters");
      std::vector<std::vector<PoseVote>> votes(models.size());
      // A small cluster's votes are few (the right pose of a 30-point object may win with 8),
      // so their ranking says less: more of them are tried.
      PointPairOptions ppo = o.point_pairs;
      if (static_cast<std::int32_t>(pts.size()) < o.sweep_small_cluster_points) ppo.max_poses = std::max(ppo.max_poses, o.sweep_small_cluster_poses);
      tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t m) {
        votes[m] = vote_poses(pair_models[m], cloud.positions, cloud.normals, pts, ppo);
      });
      std::vector<Hypothesis> tries;
      for (std::size_t m = 0; m < models.size(); ++m)
        for (const PoseVote& v : votes[m]) tries.push_back(voted_hypothesis(static_cast<std::int32_t>(m), v));
      if (auto best = best_voted(tries)) return best;
      sweep_clusters.pop_front();
    }
    return std::nullopt;
  }

  /// Tries voted hypotheses on the current cloud and returns the candidate whose verification
  /// scores best (polished); the other hypotheses that passed become sweep_runners_up.
  std::optional<ReconstructedObject> best_voted(const std::vector<Hypothesis>& tries) {
    std::vector<Start> starts(tries.size());
    tbb::parallel_for(std::size_t{0}, tries.size(), [&](std::size_t k) { starts[k] = start_pose(tries[k]); });
    // Several templates' votes, and several poses of one template, land on one object: only the
    // sweep_per_place best starts there (by the quick verification) pay for the walk.
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < tries.size(); ++k)
      if (starts[k].ok) order.push_back(k);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return starts[a].quality > starts[b].quality; });
    std::vector<std::size_t> chosen;
    std::vector<std::pair<Eigen::Vector3d, double>> places;  // center, diameter of each chosen start
    for (const std::size_t k : order) {
      const TemplateModel& m = models[static_cast<std::size_t>(tries[k].model)];
      const Eigen::Vector3d c = starts[k].pose.apply(0.5 * (m.box_min + m.box_max));
      const double d = m.diameter * starts[k].pose.scale;
      int there = 0;
      for (const auto& [pc, pd] : places)
        if ((pc - c).norm() < 0.2 * std::max(pd, d)) ++there;
      if (o.sweep_per_place > 0 && starts[k].quality > -1e300 && there >= o.sweep_per_place) continue;
      chosen.push_back(k);
      places.emplace_back(c, d);
    }
    std::sort(chosen.begin(), chosen.end());
    std::vector<Attempt> attempts(tries.size());
    tbb::parallel_for(std::size_t{0}, chosen.size(), [&](std::size_t c) { attempts[chosen[c]] = finish_hypothesis(tries[chosen[c]], starts[chosen[c]]); });
    std::vector<std::size_t> passed;
    for (std::size_t k = 0; k < attempts.size(); ++k) {
      // A start left out at a place with better ones did not fail: it is not counted.
      if (starts[k].ok && !std::binary_search(chosen.begin(), chosen.end(), k)) continue;
      tally(attempts[k].outcome);
      if (attempts[k].outcome == Outcome::Kept && spans_pieces(*attempts[k].object)) passed.push_back(k);
    }
    if (passed.empty()) return std::nullopt;
    // Best rank first; ties go to the earlier hypothesis (deterministic).
    std::stable_sort(passed.begin(), passed.end(), [&](std::size_t a, std::size_t b) {
      return rank(attempts[a].object->verification) > rank(attempts[b].object->verification);
    });
    for (std::size_t r = 1; r < passed.size(); ++r) sweep_runners_up.push_back(tries[passed[r]]);
    ReconstructedObject best = std::move(*attempts[passed.front()].object);
    const bool compete = o.sweep_challenge == SweepChallenge::Always || (o.sweep_challenge == SweepChallenge::Noisy && noise > 0.0);
    if (compete) best = challenge(std::move(best));  // its time counts as the sweep's
    best = polished(std::move(best));
    best.found_by = "point pairs";
    ++stats.sweep_objects;
    return best;
  }

  /// Tries the pending hypotheses in order, a batch at a time in parallel on the current cloud,
  /// and returns the first that yields an object; the hypotheses after it go back to the front
  /// of the queue (the cloud changes once the object is kept, so their results would be stale).
  std::optional<ReconstructedObject> try_pending() {
    while (!pending.empty()) {
      std::vector<Hypothesis> batch;
      while (!pending.empty() && static_cast<std::int32_t>(batch.size()) < o.seeds_per_batch) {
        if (!octree->is_active(pending.front().seed)) {
        } else if (repeats_failure(pending.front())) {
          ++stats.repeats;
        } else {
          batch.push_back(pending.front());
        }
        pending.pop_front();
      }
      const auto t0 = Clock::now();
      std::vector<Attempt> attempts(batch.size());
      tbb::parallel_for(std::size_t{0}, batch.size(), [&](std::size_t k) { attempts[k] = try_hypothesis(batch[k]); });
      timings.structure += since(t0);
      // Of the objects the batch yields, the one explaining the most cloud points is kept first
      // (deterministic: ties go to the earlier seed); the other candidates go back to the queue.
      std::size_t best = batch.size();
      for (std::size_t k = 0; k < batch.size(); ++k) {
        tally(attempts[k].outcome);
        if (attempts[k].outcome != Outcome::Kept && o.repeat_distance_fraction > 0.0)
          failed_starts[static_cast<std::size_t>(batch[k].model)].push_back(batch[k]);
        if (attempts[k].outcome == Outcome::Kept &&
            (best == batch.size() || attempts[k].object->verification.explained > attempts[best].object->verification.explained))
          best = k;
      }
      if (best < batch.size()) {
        for (std::size_t r = batch.size(); r-- > 0;)
          if (r != best && attempts[r].outcome == Outcome::Kept) pending.push_front(batch[r]);
        const auto tc = Clock::now();
        ReconstructedObject winner = polished(challenge(std::move(*attempts[best].object)));
        timings.challenge += since(tc);
        return winner;
      }
    }
    return std::nullopt;
  }
};

SceneReconstructor::SceneReconstructor(const PointCloud& input, const std::vector<TemplateModel>& models,
                                       const ReconstructOptions& options, Progress& progress) {
  const auto t0 = Clock::now();
  validate_options(options);
  INFERMOD_CHECK(!models.empty(), "reconstruct: the template library is empty");
  INFERMOD_CHECK(!input.empty(), "reconstruct: the point cloud is empty");
  INFERMOD_CHECK(input.has_normals(), "reconstruct: the point cloud has no normals (estimate them first)");
  validate_point_cloud(input, "point cloud");
  for (const auto& m : models) {
    INFERMOD_CHECK(m.priors.size() > 0, "template " << m.name << " has no priors");
    INFERMOD_CHECK(m.priors.options.omega == models.front().priors.options.omega,
                   "templates " << models.front().name << " and " << m.name << " were analyzed with different omega");
  }
  impl_ = std::make_unique<Impl>(models, options);
  Impl& s = *impl_;
  s.cloud.positions = input.positions;
  s.cloud.normals = input.normals;
  for (Eigen::Index i = 0; i < s.cloud.normals.rows(); ++i) {
    const float len = s.cloud.normals.row(i).norm();
    INFERMOD_CHECK(len > 0.0f, "reconstruct: normal " << i << " is zero");
    s.cloud.normals.row(i) /= len;
  }
  const Eigen::Vector3f lo = input.positions.colwise().minCoeff(), hi = input.positions.colwise().maxCoeff();
  const double extent = (hi - lo).norm();
  for (const auto& m : models)
    INFERMOD_CHECK(m.diameter <= 100.0 * std::max(extent, 1e-12),
                   "template " << m.name << " (diameter " << m.diameter << ") is more than 100 times larger than the cloud (extent "
                               << extent << "): check the units");
  const double min_delta = smallest_delta(models);
  progress.step(0.0, "indexing the cloud");
  s.tree = std::make_unique<KdTree>(s.cloud.positions);
  const double input_density = measure_cloud_density(s.cloud.positions, *s.tree, options.seed);
  // Beyond the dissertation: a cloud far denser than recognition needs is thinned on a voxel
  // grid first (every query then costs less); the indices handed out stay the input's.
  if (options.max_patch_points > 0.0 && s.cloud.size() > 1000) {
    const double target = thinning_target(models, options);
    if (recognition_density(input_density, models, options) < input_density) {
      progress.step(0.0, "thinning the cloud");
      s.cloud = voxel_downsample(s.cloud, static_cast<float>(1.0 / std::sqrt(target)), &s.voxel_of);
      s.member_offsets.assign(s.cloud.size() + 1, 0);
      for (const std::int32_t v : s.voxel_of) ++s.member_offsets[static_cast<std::size_t>(v) + 1];
      for (std::size_t k = 1; k < s.member_offsets.size(); ++k) s.member_offsets[k] += s.member_offsets[k - 1];
      s.members.resize(s.voxel_of.size());
      std::vector<std::int32_t> fill(s.member_offsets.begin(), s.member_offsets.end() - 1);
      for (std::size_t i = 0; i < s.voxel_of.size(); ++i) s.members[static_cast<std::size_t>(fill[static_cast<std::size_t>(s.voxel_of[i])]++)] = static_cast<std::int32_t>(i);
      s.tree = std::make_unique<KdTree>(s.cloud.positions);
    }
  }
  s.stats.recognition_points = s.cloud.size();
  // Beyond the dissertation: with position noise, the normals and points are smoothed
  // (prepare_noisy_cloud) and every distance test widens to what noise is left (Impl::wide).
  s.noise = scene_noise(s.cloud, models, options);
  s.stats.noise = s.noise;
  if (s.noise > 0.0) {
    progress.step(0.0, "smoothing a noisy cloud");
    s.noise = prepare_noisy_cloud(s.cloud, s.noise, options);
    s.tree = std::make_unique<KdTree>(s.cloud.positions);
  } else if (renormal_sparse_cloud(s.cloud, input_density, models, options)) {
    s.stats.sparse_normals = true;
  }
  s.stats.noise_allowed = s.noise;
  s.timings.prepare = since(t0);

  // Ground: the dominant plane (beyond the dissertation; see dominant_plane.h).
  const auto tg = Clock::now();
  if (options.ground != GroundRemoval::Off && input.size() >= 100) {
    DominantPlaneOptions dp;
    dp.distance = s.wide(options.ground_distance_fraction * min_delta);
    dp.seed = options.seed;
    const DominantPlane plane = find_dominant_plane(s.cloud, dp);
    if (options.ground == GroundRemoval::On ||
        static_cast<double>(plane.inliers.size()) >= options.ground_min_fraction * static_cast<double>(s.cloud.size()))
      s.ground = plane.inliers, s.ground_plane = plane;
  }
  if (s.ground_plane) s.orient_ground_plane();
  s.stats.ground_points = s.to_input(s.ground).size();
  s.timings.ground = since(tg);

  s.min_delta = min_delta;
  SeedOctreeOptions oo;
  oo.leaf_size = 2.0 * min_delta;
  s.octree = std::make_unique<SeedOctree>(s.cloud.positions, oo);
  s.octree->remove(s.ground);
  s.refresh_active_tree();
  s.failed_starts.resize(models.size());
  s.initial_active = s.octree->active_count();
  s.density = measure_cloud_density(s.cloud.positions, *s.tree, options.seed);
  // Beyond the dissertation: a cloud from one known viewpoint is mapped as the scanner saw it
  // (every point, the ground included: all are observations).
  if (options.use_viewpoint && input.viewpoint && s.density > 0.0) {
    s.visibility = std::make_unique<VisibilityMap>(s.cloud.positions, *input.viewpoint, s.density, options.visibility);
    s.stats.viewpoint = !s.visibility->empty();
    if (s.visibility->empty()) s.visibility.reset();
  }
  if (s.o.hypothesis.min_support_distance <= 0.0 && s.density > 0.0) s.o.hypothesis.min_support_distance = 1.0 / std::sqrt(s.density);
  s.o.hypothesis.min_support_distance = s.wide(s.o.hypothesis.min_support_distance);
  double smallest = 1e300;
  for (const auto& m : models) {
    const double e = s.density * 3.14159265358979323846 * m.priors.delta * m.priors.delta;
    s.expected.push_back(e);
    smallest = std::min(smallest, std::min<double>(e, m.priors.options.subsample_count));
    Tolerances t{m.tol_root, m.tol_ring};
    if (options.tol_root > 0.0) t.root = options.tol_root;
    if (options.tol_ring > 0.0) t.ring = options.tol_ring;
    INFERMOD_CHECK(t.root > 0.0 && t.ring > 0.0, "template " << m.name << " has no tolerances: give tol_root and tol_ring or run calibrate_tolerances");
    s.start.push_back(t);
  }
  // Fewer points than a tenth of the smallest template's surface would hold at this density
  // cannot be another object. From one viewpoint an object can show less, down to what the
  // visibility test accepts: min_visible_coverage of min_visible_share of it.
  double smallest_surface = 1e300;
  for (const auto& m : models) smallest_surface = std::min(smallest_surface, m.priors.area * s.density);
  const double least_seen = s.visibility ? options.min_visible_share * options.min_visible_coverage : 0.1;
  s.min_active = options.min_active_points > 0
                     ? options.min_active_points
                     : std::max<std::int32_t>(8, static_cast<std::int32_t>(std::max(0.5 * smallest, least_seen * smallest_surface)));
  if (options.challenge_point_pairs > 0) s.build_pair_models();
  s.timings.prepare = since(t0) - s.timings.ground;
  s.timings.total = since(t0);
}

SceneReconstructor::~SceneReconstructor() = default;

std::optional<ReconstructedObject> SceneReconstructor::next(Progress& progress) {
  Impl& s = *impl_;
  const auto t0 = Clock::now();
  struct Done {
    Impl& s;
    Clock::time_point t0;
    ~Done() { s.timings.total += since(t0); }
  } done_timer{s, t0};
  while (!s.done) {
    if (s.o.max_objects > 0 && static_cast<std::int32_t>(s.kept.size()) >= s.o.max_objects) {
      s.done = true, s.stats.stop_reason = "max_objects reached";
      break;
    }
    if (static_cast<std::int32_t>(s.octree->active_count()) < s.min_active) {
      s.done = true, s.stats.stop_reason = "too few points left";
      break;
    }
    if (auto obj = s.try_pending()) return s.handed_out(std::move(obj));
    if (static_cast<double>(s.octree->tried_active_count()) > s.o.tried_fraction * static_cast<double>(s.octree->active_count())) {
      s.step_tolerance();
      continue;
    }
    if (s.round_pos >= s.round.size()) {
      s.round = s.octree->next_round(derive_seed(s.o.seed, s.round_counter++));
      s.round_pos = 0;
      if (s.round.empty()) {
        s.step_tolerance();
        continue;
      }
    }
    const auto ts = Clock::now();
    const std::size_t end = std::min(s.round.size(), s.round_pos + static_cast<std::size_t>(s.o.seeds_per_batch));
    Indices batch;
    for (std::size_t k = s.round_pos; k < end; ++k)
      if (s.octree->is_active(s.round[k])) batch.push_back(s.round[k]);
    s.round_pos = end;
    std::vector<std::vector<Hypothesis>> found(batch.size());
    const CloudView cv = s.view();
    const std::vector<Tolerances> tol = s.current();
    tbb::parallel_for(std::size_t{0}, batch.size(), [&](std::size_t k) {
      found[k] = search_hypotheses(cv, s.models, tol, batch[k], s.expected, s.comparator, s.o.hypothesis);
    });
    s.stats.seeds += batch.size();
    // The seed patches examined their surroundings: those points count as tried (the
    // dissertation marks selected points; a seed's patch selects its neighborhood).
    for (const std::int32_t seed : batch)
      s.octree->mark_tried(s.tree->radius(s.cloud.positions.row(seed).transpose(), static_cast<float>(s.o.tried_radius_fraction * s.min_delta)));
    for (auto& f : found)
      for (auto& h : f) s.pending.push_back(h), ++s.stats.hypotheses;
    s.timings.search += since(ts);
    const double explained = 1.0 - static_cast<double>(s.octree->active_count()) / std::max<double>(1.0, s.initial_active);
    std::ostringstream msg;
    msg << "searching: " << s.kept.size() << " objects, " << s.octree->active_count() << " points left, tolerance x"
        << s.factor;
    progress.step(std::clamp(0.5 * explained + 0.5 * (1.0 - s.factor) / (1.0 - s.o.tolerance_floor + 1e-12), 0.0, 0.99), msg.str());
  }
  const bool at_limit = s.o.max_objects > 0 && static_cast<std::int32_t>(s.kept.size()) >= s.o.max_objects;
  if (s.o.sweep && !at_limit) {
    const auto ts = Clock::now();
    if (!s.sweep_started) s.start_sweep();
    auto obj = s.sweep_next(progress);
    s.timings.sweep += since(ts);
    if (obj) return s.handed_out(std::move(obj));
  }
  return std::nullopt;
}

void SceneReconstructor::accept(ReconstructedObject object) {
  impl_->octree->remove(impl_->to_internal(object.removed_points));
  impl_->refresh_active_tree();
  for (auto& f : impl_->failed_starts) f.clear();  // the cloud changed: a failed start may pass now
  impl_->kept.push_back(std::move(object));
}

void SceneReconstructor::reject(const ReconstructedObject& object) {
  const TemplateModel& m = impl_->models[static_cast<std::size_t>(object.model)];
  impl_->rejected.emplace_back(object.model, object.pose.apply(0.5 * (m.box_min + m.box_max)));
  ++impl_->stats.rejected;
}

ObjectSolid SceneReconstructor::build_solid(const ReconstructedObject& object, Progress& progress) const {
  return build_object_solid(impl_->models[static_cast<std::size_t>(object.model)], object.structure, object.pose, impl_->o.solid, progress);
}

const std::vector<ReconstructedObject>& SceneReconstructor::kept() const { return impl_->kept; }
const ReconstructStats& SceneReconstructor::stats() const { return impl_->stats; }

ReconstructResult SceneReconstructor::result() const {
  const Impl& s = *impl_;
  ReconstructResult r;
  r.objects = s.kept;
  r.ground = s.to_input(s.ground);
  const auto& mask = s.octree->active_mask();
  Indices left;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) left.push_back(static_cast<std::int32_t>(i));
  r.leftover = s.to_input(left);
  r.start_tolerances = s.start;
  r.cloud_density = s.density;
  r.stats = s.stats;
  r.timings = s.timings;
  return r;
}

ReconstructResult reconstruct_scene(const PointCloud& cloud, const std::vector<TemplateModel>& models,
                                    const ReconstructOptions& options, Progress& progress) {
  SceneReconstructor rec(cloud, models, options, progress);
  while (auto obj = rec.next(progress)) rec.accept(std::move(*obj));
  ReconstructResult r = rec.result();
  if (options.build_solids) {
    const auto t0 = Clock::now();
    // Objects in parallel (each solid's stages are only partly threaded); progress is reported
    // from this thread only, so the solids report once, before they start.
    progress.step(0.99, "building " + std::to_string(r.objects.size()) + " solids");
    tbb::parallel_for(std::size_t{0}, r.objects.size(), [&](std::size_t k) { r.objects[k].solid = rec.build_solid(r.objects[k]); });
    r.timings.solids = since(t0);
    r.timings.total += r.timings.solids;
  }
  return r;
}

}  // namespace infermod
