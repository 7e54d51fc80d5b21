#pragma once
// RefinePatchFitting of Algorithms 2 and 3: weighted point-to-plane ICP (Chen and Medioni 1992;
// the dissertation's refs. [10][11]) of template points against the active cloud points, with
// far correspondences ignored (20% of delta in the dissertation).
#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/similarity.h"

namespace infermod {

struct IcpOptions {
  int iterations = 10;               ///< Gauss-Newton steps (each re-finds correspondences); >= 1
  double max_distance = 0.0;         ///< correspondences farther than this are ignored (length); > 0
  double initial_max_distance = 0.0; ///< gate for the first iterations (length); 0 = max_distance. Lets a rough start converge.
  int initial_iterations = 3;        ///< iterations that use initial_max_distance
  double normal_angle_degrees = 60.0;  ///< pairs whose normals differ by more are ignored (keeps the far side of thin objects apart)
  int min_pairs = 6;                 ///< fewer pairs than this: stop and keep the last transform
  double tolerance = 1e-5;           ///< stop (after the initial iterations) when a step's translation plus rotation x gate is below tolerance x gate; > 0
  /// Fit the scale too (a similarity, for instances at another scale than the template): the
  /// linearized problem gains a scale about the pairs' centroid, limited to max_scale_step of
  /// the current scale per iteration.
  bool estimate_scale = false;
  double max_scale_step = 0.1;
};

struct IcpResult {
  Similarity transform;     ///< refined template -> cloud (the scale is kept unless options.estimate_scale)
  int pairs = 0;            ///< correspondences used in the last iteration
  double rms = 0.0;         ///< point-to-plane RMS of those pairs (length)
  int iterations = 0;       ///< iterations run
  bool moved = false;       ///< false when there were never enough pairs (transform = initial)
};

/// Refines initial so that source points (template coordinates, #S by 3, with unit normals)
/// land on the active cloud points: each iteration pairs every mapped source point with its
/// nearest active cloud point, drops pairs beyond the distance gate or with disagreeing
/// normals, and solves the linearized point-to-plane problem (rotation about the pairs'
/// centroid, damped so that directions the pairs do not constrain stay put). weights (empty or
/// one per source row) scale each pair. Deterministic; not threaded (callers run many at once).
IcpResult icp_refine(const CloudView& cloud, const PointsD& source, const PointsD& source_normals,
                     const Similarity& initial, const IcpOptions& options, const Eigen::VectorXd& weights = {});

}  // namespace infermod
