#pragma once
// Standard normal deviates by Box-Muller from the fixed-algorithm generator, so that a seed gives
// the same noise on every platform (std::normal_distribution is not specified bit-for-bit).
#include <cmath>
#include <cstdint>

#include "infermod/base/random.h"

namespace infermod::detail {

struct Gaussian {
  Rng rng;
  bool has_spare = false;
  double spare = 0;
  explicit Gaussian(std::uint64_t seed) : rng(seed) {}
  double operator()() {
    constexpr double kTwoPi = 6.28318530717958647692;
    if (has_spare) return has_spare = false, spare;
    double u1;
    do u1 = rng.uniform(); while (u1 <= 0.0);
    const double u2 = rng.uniform(), r = std::sqrt(-2.0 * std::log(u1));
    spare = r * std::sin(kTwoPi * u2), has_spare = true;
    return r * std::cos(kTwoPi * u2);
  }
};

}  // namespace infermod::detail
