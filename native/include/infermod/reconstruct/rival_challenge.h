#pragma once
// The compete stage of Reconstruct (beyond the dissertation): before a candidate is proposed,
// every other template gets hypotheses from seeds spread over the candidate's points, every
// template (its own too) votes for poses by point pairs around it, and a rival that accounts
// for the same place better replaces it. Similar templates (a box and a notched box) are told
// apart by which explains the data there, not by which seed came first; a box matched to the
// wrong face, or turned a quarter about its normal, is beaten by its own better pose.
#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct SceneView;

struct CompeteStageOptions {
  int seeds = 8;                      ///< seeds over a candidate's points for the rival templates; 0 = none
  int reference_points = 50;          ///< cloud points that vote for each rival's poses
  int point_pairs = 3;                ///< voted poses per template around the candidate; 0 = none
  bool rank_noisy_by_coverage = true; ///< in a noisy cloud, rank rivals by quality times coverage (false: quality alone)
  double same_place_fraction = 0.2;   ///< two candidates share a place when their centers lie within this fraction of the larger diameter
  double shared_points_fraction = 0.5;  ///< ... or when one takes this share of the other's points
  double better_factor = 1.1;         ///< a rival replaces the candidate when it ranks this many times higher
  bool half_turns = false;            ///< with a viewpoint, try the candidate's half turns about its template's axes (turn_choice.h; off: docs/reconstruct.md)
  double turn_margin = 0.01;          ///< ... and keep one that covers this much more of what the scanner could see
};

/// Whether two candidates stand at the same place by their centers and diameters.
bool same_place(const Eigen::Vector3d& a, double diameter_a, const Eigen::Vector3d& b, double diameter_b, double fraction);

/// The candidate, or the rival that beat it (compete stage, as described above).
ReconstructedObject challenge(const SceneView& scene, ReconstructedObject candidate);

}  // namespace infermod
