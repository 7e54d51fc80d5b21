#pragma once
// Point-pair-feature voting (Drost, Ulrich, Navab and Ilic 2010), beyond the dissertation:
// whole-object pose hypotheses from pairs of oriented points, for objects scanned too sparsely
// for the patch signatures of Eqs. 3.2-3.4 (a support sphere of 5% of the diagonal holds a
// handful of points on a small can in a 150x150-ray view). Every ordered pair of a template's
// oriented samples is filed under its quantized feature (distance, the two normals' angles to
// the line joining them, the angle between the normals). A pair of cloud points with the same
// feature votes for a template point and a spin about its normal; the most voted (point, spin)
// of each cloud reference point is one pose, and nearby poses pool their votes.
#include <cstdint>
#include <vector>

#include "infermod/geometry/point_cloud.h"
#include "infermod/recognize/similarity.h"

namespace infermod {

struct PointPairOptions {
  /// Distance quantum and sampling spacing of template and cloud, as a fraction of the
  /// template's diameter (bounding-box diagonal). In (0, 0.5].
  double distance_step_fraction = 0.05;
  /// Quantum of the three feature angles and of the spin angle, degrees. In [2, 90].
  double angle_step_degrees = 12.0;
  /// Cloud reference points that cast votes, spread evenly over the sampled points; >= 1.
  std::int32_t max_reference_points = 200;
  /// A cloud pair votes for at most this many of the template pairs that share its feature
  /// (evenly spaced among them); common features, such as two points on one flat face, say
  /// little and would otherwise dominate the cost. >= 1.
  std::int32_t max_votes_per_pair = 64;
  /// Poses returned, the most voted first, after pooling; >= 1.
  std::int32_t max_poses = 6;
  /// Poses pool their votes when their rotations differ by less than this (degrees) ...
  double pool_angle_degrees = 15.0;
  /// ... and the template's center lands within this fraction of its diameter.
  double pool_distance_fraction = 0.1;
};

/// A template's pair table, built once and queried for any cloud.
struct PointPairModel {
  PointsD points, normals;            ///< the template samples the pairs are made of (template coordinates)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< bounding-box center
  double diameter = 0.0;
  double distance_step = 0.0;
  double angle_step = 0.0;            ///< radians
  std::vector<std::uint32_t> keys;    ///< sorted quantized features of all ordered pairs
  std::vector<std::uint32_t> key_start;  ///< pairs with feature f are rows key_start[f] .. key_start[f + 1] - 1 (every feature value has an entry)
  std::vector<std::int32_t> reference;  ///< per pair (same order), its first point
  std::vector<float> spin;            ///< per pair, the first point's spin angle of the second (radians)
};

/// Samples points and normals (unit, outward) on a grid of distance_step_fraction x diameter
/// and files every ordered pair of samples. Throws Error for empty or mismatched input, a
/// non-positive diameter or bad options.
PointPairModel build_point_pair_model(const PointsD& points, const PointsD& normals, double diameter,
                                      const PointPairOptions& options = {});

struct PoseVote {
  Similarity pose;          ///< template -> cloud (unit scale)
  double votes = 0.0;       ///< pooled votes
  std::int32_t reference = -1;  ///< the cloud point (index into the given cloud) whose vote won
};

/// The most voted poses of the template among the given cloud points (indices into positions
/// and normals, unit outward normals), most votes first. Empty when there are fewer than three
/// sampled points.
std::vector<PoseVote> vote_poses(const PointPairModel& model, const Points& positions, const Points& normals,
                                 const Indices& points, const PointPairOptions& options = {});

}  // namespace infermod
