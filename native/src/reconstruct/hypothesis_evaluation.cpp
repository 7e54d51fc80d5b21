#include "infermod/reconstruct/hypothesis_evaluation.h"

#include <algorithm>
#include <cmath>

#include "infermod/recognize/icp_refine.h"
#include "infermod/recognize/object_pose.h"
#include "infermod/recognize/pose_support.h"
#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/reconstruct_result.h"
#include "infermod/reconstruct/scene_view.h"

namespace infermod {
namespace {

/// The root's alignment is first tested loosely: this many template samples, at this many
/// times the support distance.
constexpr int kRootSupportSamples = 60;
constexpr double kRootSupportReach = 2.0;
/// The wider initial gate holds for the first half of the coarse ICP (from one patch's
/// alignment, the template may start far off) and the first third of the object's ICP (from
/// the walk's fit, it starts close).
constexpr int kCoarseInitialDivisor = 2;
constexpr int kObjectInitialDivisor = 3;

PointsD prior_rows(const PointsD& all, const TemplatePriors& p, std::int32_t i) {
  const auto a = p.subsample_offsets[static_cast<std::size_t>(i)], b = p.subsample_offsets[static_cast<std::size_t>(i) + 1];
  return all.middleRows(a, b - a);
}

/// Algorithm 3's options for an instance of support radius delta.
StructureOptions walk_options(const SceneView& scene, double delta) {
  const StructureStageOptions& o = scene.options().structure;
  StructureOptions so;
  so.min_sample_fraction = o.min_sample_fraction;
  so.max_skew_distance = o.max_skew_distance;
  so.match_similarity = o.match_similarity;
  so.max_contradiction_fraction = o.max_contradiction_fraction;
  so.min_evidence_nodes = o.min_evidence_nodes;
  so.icp.max_distance = scene.wide(o.icp_distance_fraction * delta);
  so.icp.initial_max_distance = scene.wide(o.icp_initial_fraction * delta);
  return so;
}

/// Every stride-th dense sample of the template and its normal.
void dense_subset(const TemplateModel& model, int samples, PointsD& points, PointsD& normals) {
  const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / std::max(1, samples));
  points.resize(model.dense.rows() / step, 3);
  normals.resize(model.dense.rows() / step, 3);
  for (Eigen::Index k = 0; k < points.rows(); ++k) points.row(k) = model.dense.row(k * step), normals.row(k) = model.dense_normals.row(k * step);
}

/// The prior whose patch center lies nearest to a template-coordinate point.
std::int32_t nearest_prior(const TemplateModel& model, const Eigen::Vector3d& x) {
  std::int32_t best = 0;
  double best_d = 1e300;
  for (std::size_t i = 0; i < model.priors.frames.size(); ++i) {
    const double d = (model.priors.frames[i].center - x).squaredNorm();
    if (d < best_d) best_d = d, best = static_cast<std::int32_t>(i);
  }
  return best;
}

ReconstructedObject object_from(const SceneView& scene, const Hypothesis& h, const Similarity& pose, StructureResult s,
                                 const Verification& v, double delta) {
  const TemplateModel& model = scene.model(h.model);
  ReconstructedObject obj;
  obj.model = h.model;
  obj.template_name = model.name;
  obj.pose = pose;
  const int evidence = s.fitted + s.contradicted;
  obj.score = s.mean_similarity * (evidence > 0 ? static_cast<double>(s.fitted) / evidence : 0.0);
  obj.root_score = h.root_score;
  obj.ring_score = h.ring_score;
  obj.patches_fitted = s.fitted;
  obj.patches_inferred = s.inferred + static_cast<std::int32_t>(std::count(s.state.begin(), s.state.end(), NodeState::Unvisited));
  obj.patches_contradicted = s.contradicted;
  obj.verification = v;
  obj.removed_points = removed_points(scene, model, pose, delta);
  obj.structure = std::move(s);
  return obj;
}

}  // namespace

void count_outcome(Outcome outcome, ReconstructStats& stats) {
  switch (outcome) {
    case Outcome::StructureFailed: ++stats.structure_failures; break;
    case Outcome::VerificationFailed: ++stats.verification_failures; break;
    case Outcome::Duplicate: ++stats.duplicates; break;
    case Outcome::Kept: break;
  }
}

IcpOptions object_icp_options(const SceneView& scene, double delta) {
  const StructureStageOptions& o = scene.options().structure;
  IcpOptions icp = walk_options(scene, delta).icp;
  icp.iterations = o.object_icp_iterations;
  icp.initial_max_distance = scene.wide(o.icp_initial_fraction * delta);
  icp.initial_iterations = o.object_icp_iterations / kObjectInitialDivisor;
  return icp;
}

StartPose start_pose(const SceneView& scene, const Hypothesis& h, double beat_quality) {
  StartPose st;
  const StructureStageOptions& o = scene.options().structure;
  const TemplateModel& model = scene.model(h.model);
  const TemplatePriors& p = model.priors;
  const double delta = p.delta * h.scale;
  const StructureOptions so = walk_options(scene, delta);
  // Algorithm 2, lines 20-21: fit the root (Eq. 3.10) and refine it. A voted pose is already a
  // whole-object pose: fitting one patch first would only let it drift.
  const Similarity root_fit = h.voted ? h.root_to_cloud
                                      : icp_refine(scene.cloud, prior_rows(p.subsamples, p, h.root),
                                                   prior_rows(p.subsample_normals, p, h.root), h.root_to_cloud, so.icp)
                                            .transform;
  // Beyond the dissertation: the whole template is pulled onto the cloud from the root's
  // alignment before the walk, so that the walk starts from the object's pose rather than one
  // patch's, and a pose the cloud does not support is dropped before the walk is paid for.
  const double support_radius = scene.context.hypothesis.support_distance(delta);
  if (o.coarse_icp_iterations > 0 && o.root_support_fraction > 0.0 && !h.voted &&
      pose_support(scene.cloud, model, root_fit, kRootSupportReach * support_radius, kRootSupportSamples).fraction() <
          o.root_support_fraction * o.min_object_support)
    return st;
  Similarity start = root_fit;
  if (o.coarse_icp_iterations > 0) {
    IcpOptions coarse = so.icp;
    coarse.iterations = o.coarse_icp_iterations;
    coarse.initial_iterations = o.coarse_icp_iterations / kCoarseInitialDivisor;
    coarse.estimate_scale = o.estimate_scale;
    PointsD sub, subn;
    dense_subset(model, h.voted ? o.voted_icp_samples : o.coarse_icp_samples, sub, subn);
    start = icp_refine(scene.cloud, sub, subn, start, coarse).transform;
  }
  const double support = pose_support(scene.cloud, model, start, support_radius).fraction();
  if (support < o.min_object_support) return st;
  // Beyond the dissertation: the coarse pose is verified before the walk. A pose far below the
  // acceptance tests, or (in the competition) one that cannot beat the incumbent, stops here.
  const bool incumbent = beat_quality > -1e300;
  if (o.precheck_fraction > 0.0 || incumbent) {
    const VerifyStageOptions& vo = scene.options().verify;
    VerificationOptions quick = verification_options(scene, delta);
    quick.stride = o.precheck_stride;
    const Verification pre = verify_object(scene.cloud, model, start, quick);
    if (!covers(pre, vo, o.precheck_fraction) || pre.purity() < o.precheck_fraction * vo.min_purity) return st;
    if (incumbent && pre.quality() < beat_quality - (1.0 - o.precheck_fraction) * std::abs(beat_quality)) return st;
    st.quality = pre.quality();
  }
  st.ok = true, st.pose = start, st.support = support;
  return st;
}

Attempt finish_hypothesis(const SceneView& scene, const Hypothesis& h, const StartPose& st) {
  Attempt at;
  const StructureStageOptions& o = scene.options().structure;
  const TemplateModel& model = scene.model(h.model);
  const double delta = model.priors.delta * h.scale;
  StructureOptions so = walk_options(scene, delta);
  so.icp.iterations = o.patch_icp_iterations;
  so.icp.initial_max_distance = 0.0;
  PatchQuery q;
  q.radius = delta;
  q.alpha_degrees = scene.context.hypothesis.alpha_degrees;
  q.min_points = scene.context.hypothesis.min_points;
  const double expected = scene.context.expected[static_cast<std::size_t>(h.model)] * h.scale * h.scale;
  StructureResult s = recognize_structure(scene.cloud, model, h.root, st.pose, q, expected, scene.context.comparator, so);
  if (s.failed && !h.voted) {
    at.outcome = Outcome::StructureFailed;
    return at;
  }
  if (!h.voted && s.fitted < o.min_fitted_patches) return at;
  ObjectPoseOptions po;
  po.estimate_scale = o.estimate_scale;
  po.icp = object_icp_options(scene, delta);
  ObjectPose pose = estimate_object_pose(scene.cloud, model, s, h.scale, po);
  // The walk's patch centers can pull the pose off when few patches had data; keep the coarse
  // pose when the cloud supports it better.
  const double support_radius = scene.context.hypothesis.support_distance(delta);
  if (pose_support(scene.cloud, model, pose.pose, support_radius).fraction() < st.support) pose.pose = st.pose;
  if (near_known(scene, h.model, box_center(model, pose.pose), model.diameter * pose.pose.scale) ||
      overlaps_kept(scene, model, pose.pose)) {
    at.outcome = Outcome::Duplicate;
    return at;
  }
  if (sinks_into_ground(scene, model, pose.pose, delta)) return at;
  const Verification v = verify_object(scene.cloud, model, pose.pose, verification_options(scene, delta));
  if (!passes(v, scene.options().verify)) return at;
  at.outcome = Outcome::Kept;
  at.object = object_from(scene, h, pose.pose, std::move(s), v, delta);
  return at;
}

Attempt try_hypothesis(const SceneView& scene, const Hypothesis& h, double beat_quality) {
  const StartPose st = start_pose(scene, h, beat_quality);
  return st.ok ? finish_hypothesis(scene, h, st) : Attempt{};
}

Hypothesis voted_hypothesis(const SceneView& scene, std::int32_t m, const PoseVote& v) {
  Hypothesis h;
  h.seed = v.reference, h.model = m, h.scale = 1.0, h.root_to_cloud = v.pose, h.voted = true;
  h.root = nearest_prior(scene.model(m), v.pose.unapply(scene.cloud.positions.row(v.reference).cast<double>().transpose()));
  return h;
}

bool ranks_by_coverage(const SceneView& scene) { return scene.options().compete.rank_noisy_by_coverage && scene.noisy(); }

double rank(const SceneView& scene, const Verification& v) { return ranks_by_coverage(scene) ? v.quality() * v.coverage : v.quality(); }

}  // namespace infermod
