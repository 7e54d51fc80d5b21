#pragma once
// Welding vertices at bitwise-identical positions: the topology of a mesh exported with split
// seams.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <numeric>
#include <vector>

#include "infermod/geometry/mesh.h"

namespace infermod::detail {

/// weld[v] = the lowest index of a vertex at the same position as v.
inline std::vector<std::int32_t> weld_identical(const Points& v) {
  const auto n = static_cast<std::int32_t>(v.rows());
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::int32_t i) {
    std::array<std::uint32_t, 3> k;
    for (int c = 0; c < 3; ++c) {
      float f = v(i, c);
      if (f == 0.0f) f = 0.0f;  // -0 == +0
      std::memcpy(&k[c], &f, 4);
    }
    return k;
  };
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    const auto ka = key(a), kb = key(b);
    return ka != kb ? ka < kb : a < b;
  });
  std::vector<std::int32_t> weld(n);
  for (std::int32_t i = 0; i < n;) {
    std::int32_t j = i;
    const auto k = key(order[i]);
    while (j < n && key(order[j]) == k) weld[order[j++]] = order[i];
    i = j;
  }
  return weld;
}

}  // namespace infermod::detail
