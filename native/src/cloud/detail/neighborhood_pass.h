#pragma once
// One pass over a cloud's k-nearest neighborhoods, shared by the PCA normal estimators.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/spatial/spatial_order.h"

namespace infermod::detail {

/// Calls f(i, tree, neighbors, squared_distances) for every point i with its k nearest points
/// (nearest first), in parallel. Points are visited along a space-filling curve, so the
/// neighbor rows of consecutive queries stay in cache, and in chunks, so that progress and
/// cancellation stay on the calling thread while TBB works inside each. f must be thread-safe.
template <class F>
void for_each_neighborhood(const Points& positions, int k, Progress& progress, const char* stage, F&& f) {
  const KdTree tree(positions);
  const Indices order = spatial_order(positions);
  const std::size_t n = order.size();
  // Small enough that a pass over capped radius neighborhoods (a few hundred microseconds a
  // point on a cloud that is no surface) still polls cancellation every few seconds.
  constexpr std::size_t kChunk = 16384;
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    progress.step(0.1 + 0.9 * static_cast<double>(begin) / static_cast<double>(n), stage);
    const std::size_t end = std::min(begin + kChunk, n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 256), [&](const tbb::blocked_range<std::size_t>& r) {
      Indices neighbors;
      std::vector<float> squared;
      for (std::size_t s = r.begin(); s != r.end(); ++s) {
        const std::int32_t i = order[s];
        tree.knn(positions.row(i).transpose(), k, neighbors, squared);
        f(i, tree, neighbors, squared);
      }
    });
  }
  progress.report(1.0, stage);
}

}  // namespace infermod::detail
