#include "infermod/surface/sample_spacing.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "surface/detail/spacing.h"

namespace infermod {

namespace detail {

float sample_spacing(const KdTree& tree, const Points& samples, int k) {
  constexpr Eigen::Index kMaxQueries = 20000;
  const Eigen::Index n = samples.rows();
  const Eigen::Index stride = std::max<Eigen::Index>(1, n / kMaxQueries);
  std::vector<float> radii;
  radii.reserve(static_cast<std::size_t>(n / stride + 1));
  Indices idx;
  std::vector<float> sq;
  // Serial: at most 20,000 small queries, and the median of a fixed set is deterministic.
  for (Eigen::Index i = 0; i < n; i += stride) {
    tree.knn(samples.row(i).transpose(), k + 1, idx, sq);  // + 1: the sample itself comes first
    radii.push_back(std::sqrt(sq.back()));
  }
  auto mid = radii.begin() + static_cast<std::ptrdiff_t>(radii.size() / 2);
  std::nth_element(radii.begin(), mid, radii.end());
  const float r = *mid;
  INFERMOD_CHECK(r > 0.0f, "sample_spacing: the median distance to the " << k
                               << "-th neighbor is 0 (most samples are duplicates)");
  return r * std::sqrt(static_cast<float>(M_PI) / static_cast<float>(k));
}

}  // namespace detail

float sample_spacing(const Points& samples, int k) {
  INFERMOD_CHECK(k >= 1, "sample_spacing: k must be >= 1, got " << k);
  INFERMOD_CHECK(samples.rows() > k, "sample_spacing: need more than " << k << " samples, got " << samples.rows());
  INFERMOD_CHECK(samples.allFinite(), "sample_spacing: samples contain NaN or infinite coordinates");
  const KdTree tree(samples);
  return detail::sample_spacing(tree, samples, k);
}

}  // namespace infermod
