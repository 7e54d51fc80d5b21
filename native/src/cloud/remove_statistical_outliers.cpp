#include "infermod/cloud/remove_statistical_outliers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/spatial/spatial_order.h"

namespace infermod {

namespace {

// Mean Euclidean distance from each point to its k nearest other points. Clouds of k points
// or fewer use every other point. The nearest hit is always at distance 0 (the point or a
// coincident twin), so dropping it removes the point itself either way.
std::vector<double> mean_neighbor_distances(const Points& positions, int k) {
  const KdTree tree(positions);
  const Eigen::Index n = positions.rows();
  const int query = static_cast<int>(std::min<Eigen::Index>(static_cast<Eigen::Index>(k) + 1, n));
  std::vector<double> mean(static_cast<std::size_t>(n), 0.0);
  // Queries along a space-filling curve keep consecutive searches in cache.
  const Indices order = spatial_order(positions);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, order.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    Indices found;
    std::vector<float> squared;
    for (std::size_t s = r.begin(); s != r.end(); ++s) {
      const std::int32_t i = order[s];
      tree.knn(positions.row(i).transpose(), query, found, squared);
      double sum = 0.0;
      for (std::size_t j = 1; j < squared.size(); ++j) sum += std::sqrt(static_cast<double>(squared[j]));
      if (squared.size() > 1) mean[static_cast<std::size_t>(i)] = sum / static_cast<double>(squared.size() - 1);
    }
  });
  return mean;
}

}  // namespace

Indices statistical_inliers(const Points& positions, const StatisticalOutlierOptions& options) {
  INFERMOD_CHECK(options.k >= 1, "statistical_inliers: k must be >= 1, got " << options.k);
  INFERMOD_CHECK(std::isfinite(options.std_ratio) && options.std_ratio >= 0.0,
                 "statistical_inliers: std_ratio must be finite and >= 0, got " << options.std_ratio);
  detail::check_finite_positions(positions, "statistical_inliers");
  const Eigen::Index n = positions.rows();
  if (n == 0) return {};

  const std::vector<double> mean = mean_neighbor_distances(positions, options.k);
  // Serial sums: a parallel reduction would make the threshold depend on the thread count.
  double sum = 0.0;
  for (const double d : mean) sum += d;
  const double average = sum / static_cast<double>(n);
  double spread = 0.0;
  for (const double d : mean) spread += (d - average) * (d - average);
  // Sample standard deviation, as PCL and Open3D use.
  const double stddev = n > 1 ? std::sqrt(spread / static_cast<double>(n - 1)) : 0.0;
  const double threshold = average + options.std_ratio * stddev;

  Indices inliers;
  inliers.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    if (mean[static_cast<std::size_t>(i)] <= threshold) inliers.push_back(static_cast<std::int32_t>(i));
  return inliers;
}

}  // namespace infermod
