#include "infermod/spatial/spatial_order.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

namespace infermod {

namespace {

constexpr int kBitsPerAxis = 21;  // 3 x 21 bits fill a 64-bit code

// Spreads the low 21 bits of x so that two zero bits separate each of them.
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffffULL;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

struct Coded {
  std::uint64_t code;
  std::int32_t index;
  bool operator<(const Coded& o) const { return code != o.code ? code < o.code : index < o.index; }
};

}  // namespace

Indices spatial_order(const Points& positions) {
  const auto n = static_cast<std::int32_t>(positions.rows());
  if (n == 0) return {};
  const Eigen::Vector3f lo = positions.colwise().minCoeff().transpose();
  const Eigen::Vector3f hi = positions.colwise().maxCoeff().transpose();
  const float cells = static_cast<float>((1 << kBitsPerAxis) - 1);
  // One scale for all axes keeps the cells cubic, so flat clouds still get a 2D curve.
  const float extent = std::max((hi - lo).maxCoeff(), 1e-30f);
  const float scale = cells / extent;
  std::vector<Coded> coded(static_cast<std::size_t>(n));
  tbb::parallel_for(tbb::blocked_range<std::int32_t>(0, n, 8192), [&](const tbb::blocked_range<std::int32_t>& r) {
    for (std::int32_t i = r.begin(); i != r.end(); ++i) {
      std::uint64_t code = 0;
      for (int axis = 0; axis < 3; ++axis) {
        const float cell = std::min(cells, std::max(0.0f, (positions(i, axis) - lo[axis]) * scale));
        code |= spread_bits(static_cast<std::uint64_t>(cell)) << axis;
      }
      coded[static_cast<std::size_t>(i)] = Coded{code, i};
    }
  });
  // (code, index) pairs are unique, so the result does not depend on the thread count.
  tbb::parallel_sort(coded.begin(), coded.end());
  Indices order(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < coded.size(); ++i) order[i] = coded[i].index;
  return order;
}

}  // namespace infermod
