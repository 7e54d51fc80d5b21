#include "infermod/cloud/estimate_adaptive_normals.h"

#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "cloud/detail/neighborhood_pass.h"
#include "cloud/detail/plane_fit.h"
#include "infermod/base/error.h"

namespace infermod {
namespace {

const char* const kStage = "estimating normals (adaptive neighborhoods)";

void check_options(const AdaptiveNormalOptions& o) {
  INFERMOD_CHECK(!o.sizes.empty(), "estimate_adaptive_normals: give at least one neighborhood size");
  for (const int k : o.sizes) INFERMOD_CHECK(k >= 3, "estimate_adaptive_normals: neighborhood sizes must be >= 3, got " << k);
  INFERMOD_CHECK(o.min_line_ratio >= 0.0 && o.min_line_ratio < 1.0, "estimate_adaptive_normals: min_line_ratio must be in [0, 1), got " << o.min_line_ratio);
}

/// The normal of one point from its neighbors (nearest first, the point itself first). The
/// scatter grows one neighbor at a time about the point itself (in double: the offsets are
/// small), so every size costs one eigen-decomposition.
Eigen::Vector3f adaptive_normal(const Points& positions, const Indices& neighbors, const std::vector<int>& sizes, double min_line_ratio) {
  const Eigen::Vector3d origin = positions.row(neighbors[0]).transpose().cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  double best_variation = 2.0;
  Eigen::Vector3f best = Eigen::Vector3f::UnitZ(), fallback = best;
  std::size_t used = 0;
  for (const int k : sizes) {
    const std::size_t upto = std::min(neighbors.size(), static_cast<std::size_t>(k));
    for (; used < upto; ++used) {
      const Eigen::Vector3d d = positions.row(neighbors[used]).transpose().cast<double>() - origin;
      sum += d;
      outer += d * d.transpose();
    }
    if (used < 3) continue;
    const Eigen::Matrix3d cov = outer - sum * sum.transpose() / static_cast<double>(used);
    const detail::ScatterPlane plane = detail::scatter_plane(cov);
    fallback = plane.normal;
    const double total = plane.values.sum();
    if (!(total > 0.0) || plane.values[1] < min_line_ratio * plane.values[2]) continue;
    const double variation = plane.values[0] / total;
    if (variation < best_variation) best_variation = variation, best = plane.normal;
  }
  return best_variation <= 1.0 ? best : fallback;
}

}  // namespace

Points estimate_adaptive_normals(const Points& positions, const AdaptiveNormalOptions& options, Progress& progress) {
  check_options(options);
  INFERMOD_CHECK(positions.rows() >= 3, "estimate_adaptive_normals: need at least 3 points, got " << positions.rows());
  detail::check_finite_positions(positions, "estimate_adaptive_normals");
  progress.step(0.0, kStage);
  std::vector<int> sizes = options.sizes;
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  const int k = static_cast<int>(std::min<Eigen::Index>(sizes.back(), positions.rows()));
  Points normals(positions.rows(), 3);
  detail::for_each_neighborhood(positions, k, progress, kStage,
                                 [&](std::int32_t i, const KdTree&, const Indices& neighbors, const std::vector<float>&) {
                                   normals.row(i) = adaptive_normal(positions, neighbors, sizes, options.min_line_ratio).transpose();
                                 });
  return normals;
}

}  // namespace infermod
