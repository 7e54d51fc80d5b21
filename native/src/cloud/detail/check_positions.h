#pragma once
// Input checks shared by the cloud algorithms.
#include "infermod/base/error.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod::detail {

/// Throws Error naming the first point with a NaN or infinite coordinate; what names the caller.
/// A single non-finite coordinate would otherwise poison the kd-tree or the voxel grid silently.
inline void check_finite_positions(const Points& positions, const char* what) {
  if (positions.allFinite()) return;
  for (Eigen::Index i = 0; i < positions.rows(); ++i)
    INFERMOD_CHECK(positions.row(i).allFinite(), what << ": point " << i << " has a NaN or infinite coordinate");
}

/// Throws Error unless normals has one row per position.
inline void check_normals_match(const Points& positions, const Points& normals, const char* what) {
  INFERMOD_CHECK(normals.rows() == positions.rows(),
                 what << ": " << normals.rows() << " normals for " << positions.rows() << " points");
}

}  // namespace infermod::detail
