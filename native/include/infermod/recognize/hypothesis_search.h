#pragma once
// Algorithm 2 for one seed point: the cloud patch at the seed (once per support radius, and per
// concentric sphere when searching scales, Example 13), root matching of every allowed prior
// of every template (Eq. 3.7), and ring matching (Eqs. 3.8-3.9) of the best roots.
#include <algorithm>
#include <optional>
#include <vector>

#include "infermod/recognize/pose_support.h"
#include "infermod/recognize/ring_score.h"

namespace infermod {

struct HypothesisOptions {
  double alpha_degrees = 95.0;  ///< normal filter of cloud patches (Eq. 3.1's alpha)
  int ring = 2;                 ///< r_max of Eq. 3.9 (0..2; 0 = the root alone decides)
  int min_points = 8;           ///< a seed patch needs at least this many points
  double min_point_fraction = 0.3;  ///< ... and this fraction of a fully seen patch's expected count
  int roots_per_seed = 3;       ///< templates per seed whose best root match gets an alignment and a ring test
  /// Alignment search (beyond the dissertation; pose_support.h): each root match is tried
  /// under the four axis-sign choices and, when the cloud patch spreads about equally in its
  /// two main directions (second/first variance above spin_ratio), spun about its third axis in
  /// spin_steps steps; the alignment whose posed template the cloud supports best is kept.
  /// false = the single alignment of Eq. 3.10.
  bool search_alignments = true;
  double spin_ratio = 0.6;
  int spin_steps = 8;
  double support_distance_fraction = 0.3;  ///< pose support distance, fraction of delta
  /// ... but at least this (length): in a sparse cloud the nearest point to a right pose's
  /// surface sample is about a point spacing away. The scene loop sets it to the cloud's
  /// mean spacing 1 / sqrt(density) when it is 0.
  double min_support_distance = 0.0;
  /// The pose support distance for an instance whose support radius is delta (length).
  double support_distance(double delta) const { return std::max(support_distance_fraction * delta, min_support_distance); }
  int coarse_support_samples = 40;  ///< template samples scoring each alignment while choosing (the chosen one is re-scored with 120)
  double min_support = 0.1;     ///< a hypothesis needs at least this pose support fraction
  /// Relative support radii tried at each seed (Example 13's concentric spheres, delta_step):
  /// an instance at scale s of its template has the template's patches at radius s * delta.
  std::vector<double> scales{1.0};
};

struct Hypothesis {
  std::int32_t seed = -1;        ///< cloud point the match started from
  std::int32_t model = -1;       ///< template index
  std::int32_t root = -1;        ///< root prior
  double scale = 1.0;            ///< instance scale (the concentric sphere that matched)
  Similarity root_to_cloud;      ///< Eq. 3.10's T_{n->c} T_{p->n}, with the scale set to `scale`
  double root_score = 0.0;       ///< Eq. 3.7
  double ring_score = 0.0;       ///< Eq. 3.9
  double support = 0.0;          ///< pose_support fraction of the chosen alignment
  /// A whole-object pose from point-pair voting (point_pair_voting.h) rather than a root patch
  /// match. The walk still places the patches (the solid is built from them), but neither too
  /// few fitted patches (a sparse scan gives patches too few points) nor contradicting ones
  /// (a partly seen object's patches contradict often, docs/reconstruct.md) reject it; the
  /// object-level verification and the competition decide.
  bool voted = false;
};

/// Per template, the tolerances in force (already multiplied by the scene loop's factor).
struct Tolerances {
  double root = 0.0;
  double ring = 0.0;
};

/// The hypotheses at seed: every template's best root (Eq. 3.7) that clears its tolerance, the
/// roots_per_seed that clear it by the largest factor, each aligned and ring-tested (Eq. 3.9);
/// those passing, in that order. Empty when none passes.
/// expected_points(model, scale) is what a fully seen patch of that template would hold.
/// Thread-safe (the cloud and models are only read).
std::vector<Hypothesis> search_hypotheses(const CloudView& cloud, const std::vector<TemplateModel>& models,
                                            const std::vector<Tolerances>& tolerances, std::int32_t seed,
                                            const std::vector<double>& expected_points_at_unit_scale,
                                            const SignatureComparator& comparator, const HypothesisOptions& options);

/// Eq. 3.10's alignment of prior frame onto cloud frame: rotation from the frames (the cloud
/// frame's axes flipped by flip), translation taking the prior patch's center of mass onto the
/// cloud patch's, and the given scale (the frames' own scale ratio is the noisiest part of
/// the estimate, and the scale is known from the sphere that matched).
Similarity align_frames(const CanonicalFrame& prior, const CanonicalFrame& cloud, const Eigen::Matrix3d& flip, double scale);

}  // namespace infermod
