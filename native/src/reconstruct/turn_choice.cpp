#include "infermod/reconstruct/turn_choice.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "infermod/priors/symmetry_detection.h"
#include "infermod/recognize/icp_refine.h"
#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/hypothesis_evaluation.h"
#include "infermod/reconstruct/rival_challenge.h"
#include "infermod/reconstruct/scene_view.h"

namespace infermod {
namespace {

/// A turn within this angle of a symmetry is that symmetry (the detected axes are estimates).
constexpr double kSameTurnDegrees = 10.0;

/// Whether rotation r (about the symmetry center) is one of the template's symmetries.
bool is_symmetry(const Symmetries& sym, const Eigen::Matrix3d& r) {
  if (sym.spherical) return true;
  const double cos_limit = std::cos(kSameTurnDegrees * 3.14159265358979323846 / 180.0);
  for (const Eigen::Matrix3d& d : sym.discrete) {
    const Eigen::Matrix3d rest = d.transpose() * r;
    // With a continuous axis, d composed with any turn about the axis is a symmetry: rest must
    // keep the axis where it is.
    if (sym.continuous ? (rest * sym.axis).dot(sym.axis) >= cos_limit
                       : rotation_angle_degrees(rest, Eigen::Matrix3d::Identity()) <= kSameTurnDegrees)
      return true;
  }
  return false;
}

/// pose after turning the template by r about center (template coordinates).
Similarity turned(const Similarity& pose, const Eigen::Matrix3d& r, const Eigen::Vector3d& center) {
  Similarity t;
  t.rotation = r;
  t.translation = center - r * center;
  return pose.compose(t);
}

struct Turned {
  bool ok = false;
  Similarity pose;
  Verification verification;
};

}  // namespace

std::vector<Eigen::Matrix3d> asymmetric_half_turns(const TemplateModel& model) {
  std::vector<Eigen::Matrix3d> turns;
  const Symmetries& sym = model.priors.symmetries;
  if (sym.spherical || model.mesh.faces.rows() == 0) return turns;
  const Eigen::Matrix3d axes = surface_principal_axes(model.mesh.vertices, model.mesh.faces, sym.center);
  for (int a = 0; a < 3; ++a) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(3.14159265358979323846, axes.col(a).normalized()).toRotationMatrix();
    if (!is_symmetry(sym, r)) turns.push_back(r);
  }
  return turns;
}

ReconstructedObject choose_turn(const SceneView& scene, ReconstructedObject best) {
  const CompeteStageOptions& o = scene.options().compete;
  if (!o.half_turns || !scene.cloud.visibility || best.verification.visible == 0) return best;
  const TemplateModel& model = scene.model(best.model);
  const std::vector<Eigen::Matrix3d> turns = asymmetric_half_turns(model);
  if (turns.empty()) return best;
  const double delta = model.priors.delta * best.pose.scale;
  const VerificationOptions vo = verification_options(scene, delta);
  const IcpOptions icp = object_icp_options(scene, delta);
  const Eigen::Vector3d center = box_center(model, best.pose);
  std::vector<Turned> tried(turns.size());
  tbb::parallel_for(std::size_t{0}, turns.size(), [&](std::size_t k) {
    Turned& t = tried[k];
    t.pose = icp_refine(scene.cloud, model.dense, model.dense_normals, turned(best.pose, turns[k], model.priors.symmetries.center), icp).transform;
    if (!same_place(box_center(model, t.pose), model.diameter, center, model.diameter, o.same_place_fraction)) return;
    t.verification = verify_object(scene.cloud, model, t.pose, vo);
    t.ok = passes(t.verification, scene.options().verify);
  });
  const Turned* pick = nullptr;
  double to_beat = best.verification.visible_coverage() + o.turn_margin;
  for (const Turned& t : tried)
    if (t.ok && t.verification.visible_coverage() > to_beat) pick = &t, to_beat = t.verification.visible_coverage();
  if (!pick) return best;
  // The walk's patches move with the object (the solid is built from them).
  const Similarity move = pick->pose.compose(best.pose.inverse());
  for (auto& t : best.structure.transforms) t = move.compose(t);
  best.pose = pick->pose;
  best.verification = pick->verification;
  best.removed_points = removed_points(scene, model, pick->pose, delta);
  best.turned = true;
  return best;
}

}  // namespace infermod
