#include "infermod/sampling/hammersley_sphere.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "infermod/base/error.h"

namespace infermod {
namespace {

/// i's binary digits mirrored about the binary point: 1 -> 0.5, 2 -> 0.25, 3 -> 0.75, ...
double radical_inverse_base2(std::uint32_t i) {
  double value = 0.0, digit = 0.5;
  for (; i != 0; i >>= 1, digit *= 0.5)
    if (i & 1u) value += digit;
  return value;
}

}  // namespace

Points hammersley_sphere(int count) {
  INFERMOD_CHECK(count >= 1, "the number of Hammersley points must be >= 1, got " << count);
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  Points out(count, 3);
  for (int i = 0; i < count; ++i) {
    // Uniform z gives uniform area on the sphere (Archimedes' hat-box theorem).
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double phi = kTwoPi * radical_inverse_base2(static_cast<std::uint32_t>(i));
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.row(i) << static_cast<float>(rho * std::cos(phi)), static_cast<float>(rho * std::sin(phi)), static_cast<float>(z);
  }
  return out;
}

}  // namespace infermod
