#pragma once
// exp(x) for the Gaussian weights of the surface algorithms (x < 88), written so that loops over
// neighbors vectorize: 2^(x log2 e) split into an integer power, set directly in the float's
// exponent bits, and a degree-5 polynomial for 2^f on [0, 1) (relative error below 1e-7, about
// one float ulp). Arguments below -87 return 0 rather than a denormal.
#include <cstdint>
#include <cstring>

namespace infermod::detail {

inline float fast_exp(float x) {
  constexpr float kLog2e = 1.44269504088896341f;
  float y = x * kLog2e;
  y = y < -126.0f ? -126.0f : y;
  // floor(y) without a library call: truncation, corrected for negative non-integers.
  const auto truncated = static_cast<std::int32_t>(y);
  const std::int32_t whole = truncated - (static_cast<float>(truncated) > y ? 1 : 0);
  const float f = y - static_cast<float>(whole);
  // 2^f on [0, 1): least-squares fit of degree 5.
  float p = 1.8775767e-3f;
  p = p * f + 8.9893397e-3f;
  p = p * f + 5.5826318e-2f;
  p = p * f + 2.4015361e-1f;
  p = p * f + 6.9315308e-1f;
  p = p * f + 9.9999994e-1f;
  const std::int32_t bits = (whole + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  const float r = p * scale;
  return x < -87.0f ? 0.0f : r;
}

}  // namespace infermod::detail
