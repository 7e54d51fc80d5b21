#include "infermod/cloud/estimate_normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "cloud/detail/neighbourhood_scatter.h"
#include "cloud/detail/plane_fit.h"
#include "infermod/core/error.h"
#include "infermod/spatial/kd_tree.h"
#include "spatial/detail/spatial_order.h"

namespace infermod {

namespace {

constexpr std::size_t kChunk = 65536;
const char* const kStage = "estimating normals";

// Points order[begin .. end); visiting them along a space-filling curve keeps the neighbour
// rows of consecutive queries in cache.
void estimate_range(const KdTree& tree, const Points& positions, int k, float radius, const Indices& order, std::size_t begin,
                    std::size_t end, Points& normals) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    Indices neighbours;
    std::vector<float> squared;
    for (std::size_t s = r.begin(); s != r.end(); ++s) {
      const std::int32_t i = order[s];
      tree.knn(positions.row(i).transpose(), k, neighbours, squared);
      if (radius > 0.0f && squared.back() < radius * radius) neighbours = tree.radius(positions.row(i).transpose(), radius);
      normals.row(i) = detail::scatter_plane(detail::neighbourhood_scatter(positions, neighbours)).normal.transpose();
    }
  });
}

}  // namespace

Points estimate_normals(const Points& positions, const NormalEstimationOptions& options, Progress& progress) {
  INFERMOD_CHECK(options.k >= 3, "estimate_normals: k must be >= 3, got " << options.k);
  INFERMOD_CHECK(options.radius >= 0.0 && std::isfinite(options.radius), "estimate_normals: radius must be >= 0, got " << options.radius);
  INFERMOD_CHECK(positions.rows() >= 3, "estimate_normals: need at least 3 points, got " << positions.rows());
  detail::check_finite_positions(positions, "estimate_normals");
  progress.step(0.0, kStage);

  const KdTree tree(positions);
  // More neighbours than points would only repeat the whole cloud; KdTree clamps k anyway.
  const int k = static_cast<int>(std::min<Eigen::Index>(options.k, positions.rows()));
  const Indices order = detail::spatial_order(positions);
  const std::size_t n = order.size();
  Points normals(positions.rows(), 3);
  // Chunks keep progress and cancellation on the calling thread while TBB works inside each.
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    progress.step(0.1 + 0.9 * static_cast<double>(begin) / static_cast<double>(n), kStage);
    estimate_range(tree, positions, k, static_cast<float>(options.radius), order, begin, std::min(begin + kChunk, n), normals);
  }
  progress.report(1.0, kStage);
  return normals;
}

}  // namespace infermod
