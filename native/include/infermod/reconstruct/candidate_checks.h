#pragma once
// The verify and remove stages of Reconstruct: the tests a posed candidate must pass before it
// is proposed (the dissertation's unperformed "third test" among them), the pose polish, and
// the cloud points a kept object takes (Algorithm 4, lines 7-8).
#include <vector>

#include "infermod/recognize/object_verification.h"
#include "infermod/recognize/point_removal.h"
#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct SceneView;

struct VerifyStageOptions {
  double min_coverage = 0.08;          ///< share of the template's surface its explained points must cover
  double min_purity = 0.75;            ///< share of the points in its box near its surface it must explain
  double max_violation_ratio = 0.15;   ///< observed points deep inside it, at most this many per explained point
  double fit_distance_fraction = 0.25; ///< a point is explained within this fraction of delta of the posed surface
  double fit_ground_sigmas = 3.0;      ///< ... or within this many of the removed floor's spread sigmas, if farther; 0 = not
  double inside_depth_fraction = 0.5;  ///< a point deeper inside than this fraction of delta is a violation
  double purity_shell_fraction = 1.0;  ///< purity counts the box's points within this fraction of delta of the surface, or inside; 0 = the whole box
  double min_visible_coverage = 0.6;   ///< single view: or cover this share of what its scanner could see of it ...
  double min_visible_share = 0.02;     ///< ... when that is at least this share of the template
  double max_seen_through = 0.3;       ///< single view: fails when the scanner looked through more than this share of what it could see
  double duplicate_fraction = 0.3;     ///< skipped when this fraction of its diameter from a kept or rejected object of its template
  double max_overlap_fraction = 0.1;   ///< skipped when more of its surface lies inside a kept object
  double max_below_ground = 0.1;       ///< fails when more of its template lies deeper than below_ground_depth_fraction under the floor; 1 = no test
  double below_ground_depth_fraction = 1.0;  ///< ... x delta
  std::vector<double> polish_steps = {0.5, 0.25};  ///< slides along its axes (fractions of delta) while it explains its region better; empty = no polish
};

struct RemoveStageOptions {
  RemovalMode mode = RemovalMode::Surface;  ///< which points a kept object takes: near its surface, or all in its box
  double fraction = 0.5;               ///< margin and surface distance, fraction of delta
  double margin = 0.0;                 ///< the box grows by this on every side (length); 0 = fraction x delta
  double distance = 0.0;               ///< surface distance (length); 0 = fraction x delta
};

/// The verification's distances for an instance of support radius delta, at least what the
/// noise allows for.
VerificationOptions verification_options(const SceneView& scene, double delta);
/// Coverage of the whole template or, with a viewpoint, of what its scanner could see of it;
/// fraction scales both limits (the check before the walk is looser).
bool covers(const Verification& v, const VerifyStageOptions& options, double fraction);
/// Every acceptance test: coverage, purity, violations, and with a viewpoint the
/// looked-through share.
bool passes(const Verification& v, const VerifyStageOptions& options);

/// Whether an object of model centered at center lies within duplicate_fraction of diameter of
/// a kept or rejected object of the same template.
bool near_known(const SceneView& scene, std::int32_t model, const Eigen::Vector3d& center, double diameter);
/// Whether more than max_overlap_fraction of the posed template's surface lies inside a kept
/// object (behind its nearest surface sample, deeper than inside_depth): two solids cannot
/// share space.
bool overlaps_kept(const SceneView& scene, const TemplateModel& model, const Similarity& pose);
/// Whether more than max_below_ground of the posed template's samples lie deeper than
/// below_ground_depth_fraction x delta under the removed floor: a floor is solid, and one view
/// cannot see under an object, so nothing else contradicts a pose sunk into it.
bool sinks_into_ground(const SceneView& scene, const TemplateModel& model, const Similarity& pose, double delta);

/// The active points an object of model at pose would take out of the cloud.
Indices removed_points(const SceneView& scene, const TemplateModel& model, const Similarity& pose, double delta);
/// The object slid along its template's axes while it accounts for its region better
/// (pose_polish.h); its verification, patches and points follow the new pose.
ReconstructedObject polished(const SceneView& scene, ReconstructedObject object);

}  // namespace infermod
