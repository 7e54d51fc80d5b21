#pragma once
// Unoriented surface normals from local principal component analysis.
#include "infermod/core/progress.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct NormalEstimationOptions {
  int k = 16;  ///< neighbours per point, the point itself included; >= 3
};

/// For each point, the eigenvector of the smallest eigenvalue of the covariance of its k
/// nearest neighbours (double precision accumulation), unit length, sign arbitrary.
/// Threaded (TBB). Throws Error for fewer than 3 points or k < 3; Cancelled via progress.
Points estimate_normals(const Points& positions, const NormalEstimationOptions& options = {},
                        Progress& progress = no_progress());

}  // namespace infermod
