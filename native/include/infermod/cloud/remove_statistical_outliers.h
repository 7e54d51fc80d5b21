#pragma once
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct StatisticalOutlierOptions {
  int k = 16;             ///< neighbors whose mean distance describes a point (itself excluded)
  double std_ratio = 2.0; ///< a point is an outlier when its mean distance exceeds mean + std_ratio * stddev
};

/// Indices (ascending) of the points that are not statistical outliers (the PCL/Open3D rule
/// above). Threaded. Throws Error when k < 1 or std_ratio is negative or not finite.
Indices statistical_inliers(const Points& positions, const StatisticalOutlierOptions& options = {});

}  // namespace infermod
