#pragma once
// The scatter matrix of a set of neighbors, shared by the PCA steps of cloud/.
#include <Eigen/Core>

#include "infermod/geometry/point_cloud.h"

namespace infermod::detail {

// Sum of outer products about the neighborhood mean, in double: float sums of squared
// coordinates far from the origin lose the small spread across a thin surface. Divide by the
// count (or count - 1) for a covariance.
inline Eigen::Matrix3d neighborhood_scatter(const Points& positions, const Indices& neighbors) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::int32_t j : neighbors) mean += positions.row(j).transpose().cast<double>();
  mean /= static_cast<double>(neighbors.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const std::int32_t j : neighbors) {
    const Eigen::Vector3d d = positions.row(j).transpose().cast<double>() - mean;
    cov.selfadjointView<Eigen::Lower>().rankUpdate(d);
  }
  return cov.selfadjointView<Eigen::Lower>();
}

}  // namespace infermod::detail
