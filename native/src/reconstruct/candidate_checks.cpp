#include "infermod/reconstruct/candidate_checks.h"

#include <algorithm>
#include <cmath>

#include "infermod/recognize/pose_polish.h"
#include "infermod/reconstruct/scene_view.h"

namespace infermod {
namespace {

/// A point stands for 1 / density of surface: a disc of radius about 1 / sqrt(pi density).
constexpr double kCoverDiscRadius = 0.56;
/// Template samples tested for overlap with a kept object, and for lying under the floor.
constexpr Eigen::Index kOverlapSamples = 200;
constexpr Eigen::Index kBelowGroundSamples = 500;

}  // namespace

VerificationOptions verification_options(const SceneView& scene, double delta) {
  const VerifyStageOptions& o = scene.options().verify;
  VerificationOptions vo;
  vo.fit_distance = std::max(scene.wide(o.fit_distance_fraction * delta), o.fit_ground_sigmas * scene.prepared.ground_spread());
  vo.inside_depth = scene.wide(o.inside_depth_fraction * delta);
  vo.shell_distance = o.purity_shell_fraction > 0.0 ? scene.wide(o.purity_shell_fraction * delta) : 0.0;
  const double density = scene.prepared.density;
  vo.cover_radius = density > 0.0 ? kCoverDiscRadius / std::sqrt(density) : 0.0;
  return vo;
}

bool covers(const Verification& v, const VerifyStageOptions& o, double fraction) {
  if (v.coverage >= fraction * o.min_coverage) return true;
  return v.visibility_tested > 0 && v.visible >= o.min_visible_share * v.visibility_tested &&
         v.visible_coverage() >= fraction * o.min_visible_coverage;
}

bool passes(const Verification& v, const VerifyStageOptions& o) {
  if (v.visibility_tested > 0 && v.seen_through > o.max_seen_through * v.visible) return false;
  return covers(v, o, 1.0) && v.purity() >= o.min_purity && v.violations <= o.max_violation_ratio * v.explained;
}

bool near_known(const SceneView& scene, std::int32_t model, const Eigen::Vector3d& center, double diameter) {
  const double limit = scene.options().verify.duplicate_fraction * diameter;
  const TemplateModel& m = scene.model(model);
  for (const auto& k : scene.kept)
    if (k.model == model && (box_center(m, k.pose) - center).norm() < limit) return true;
  for (const auto& r : scene.rejected)
    if (r.model == model && (r.center - center).norm() < limit) return true;
  return false;
}

bool overlaps_kept(const SceneView& scene, const TemplateModel& model, const Similarity& pose) {
  const VerifyStageOptions& o = scene.options().verify;
  const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / kOverlapSamples);
  const Eigen::Vector3d center = box_center(model, pose);
  const double radius = 0.5 * model.diameter * pose.scale;
  Indices nn;
  std::vector<float> d2;
  for (const auto& k : scene.kept) {
    const TemplateModel& km = scene.model(k.model);
    if ((box_center(km, k.pose) - center).norm() > radius + 0.5 * km.diameter * k.pose.scale) continue;
    const Similarity inv = k.pose.inverse();
    const double depth = scene.wide(o.inside_depth_fraction * km.priors.delta);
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

bool sinks_into_ground(const SceneView& scene, const TemplateModel& model, const Similarity& pose, double delta) {
  const VerifyStageOptions& o = scene.options().verify;
  const auto& ground = scene.prepared.ground_plane;
  if (!ground || o.max_below_ground >= 1.0 || model.dense.rows() == 0) return false;
  const double depth = scene.wide(o.below_ground_depth_fraction * delta);
  const Eigen::Index step = std::max<Eigen::Index>(1, model.dense.rows() / kBelowGroundSamples);
  std::size_t tested = 0, under = 0;
  for (Eigen::Index j = 0; j < model.dense.rows(); j += step, ++tested)
    under += ground->normal.dot(pose.apply(model.dense.row(j).transpose())) + ground->offset < -depth;
  return static_cast<double>(under) > o.max_below_ground * static_cast<double>(tested);
}

Indices removed_points(const SceneView& scene, const TemplateModel& model, const Similarity& pose, double delta) {
  const RemoveStageOptions& o = scene.options().remove;
  RemovalOptions ro;
  ro.mode = o.mode;
  ro.margin = o.margin > 0.0 ? o.margin : scene.wide(o.fraction * delta);
  ro.distance = o.distance > 0.0 ? o.distance : scene.wide(o.fraction * delta);
  return points_to_remove(scene.cloud, model, pose, ro);
}

ReconstructedObject polished(const SceneView& scene, ReconstructedObject obj) {
  const VerifyStageOptions& o = scene.options().verify;
  if (o.polish_steps.empty()) return obj;
  const TemplateModel& model = scene.model(obj.model);
  const double delta = model.priors.delta * obj.pose.scale;
  PosePolishOptions pp;
  for (const double f : o.polish_steps) pp.steps.push_back(f * delta);
  const PolishedPose p = polish_pose(scene.cloud, model, obj.pose, verification_options(scene, delta), pp);
  if (p.moves == 0 || !passes(p.verification, o)) return obj;
  // The walk's patches move with the object (the solid is built from them).
  const Similarity move = p.pose.compose(obj.pose.inverse());
  for (auto& t : obj.structure.transforms) t = move.compose(t);
  obj.pose = p.pose;
  obj.verification = p.verification;
  obj.removed_points = removed_points(scene, model, p.pose, delta);
  return obj;
}

}  // namespace infermod
