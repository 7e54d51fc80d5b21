#pragma once
// Unoriented surface normals from local principal component analysis.
#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct NormalEstimationOptions {
  int k = 16;  ///< neighbors per point, the point itself included; >= 3
  /// > 0: every point within this radius instead, when that is more than k (a wider
  /// neighborhood averages position noise out of the normal); 0 = the k nearest only
  double radius = 0.0;
  /// with radius: at most this many of those points, the nearest (>= k), so that a radius taken
  /// from a measured noise stays bounded work on a cloud far denser than a surface (docs/robustness.md)
  int max_neighbors = 1024;
};

/// For each point, the eigenvector of the smallest eigenvalue of the covariance of its k
/// nearest neighbors (or its up to max_neighbors nearest within options.radius) (double precision
/// accumulation), unit length, sign arbitrary. Threaded (TBB). Throws Error for fewer than 3
/// points, k < 3 or max_neighbors < k; Cancelled via progress.
Points estimate_normals(const Points& positions, const NormalEstimationOptions& options = {},
                        Progress& progress = no_progress());

}  // namespace infermod
