#pragma once
// The standard deviation of a cloud's position noise, measured on the cloud itself. The
// dissertation takes the noise as given (Ch. III C, Example 3); a scan does not say, and every
// distance test of recognition must stay wider than it.
#include <cstdint>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct NoiseEstimationOptions {
  double radius = 0.0;          ///< first neighborhood radius (length); > 0. Small against the surface's curvature radii
  double radius_sigmas = 5.0;   ///< the radius doubles until it is this many estimated sigmas (in a ball narrower than the noise the spread stays near a quarter of the radius)
  double quantile = 0.25;       ///< of the per-point spreads: the flattest parts of the surface decide
  std::int32_t samples = 2000;  ///< points measured (a fixed random subset)
  std::int32_t min_neighbors = 20;  ///< a ball with fewer does not count; when most balls have fewer, the radius doubles
  std::uint64_t seed = 1;
};

struct NoiseEstimate {
  double sigma = 0.0;           ///< estimated per-coordinate sigma (length)
  double radius = 0.0;          ///< the neighborhood radius the estimate settled at
  std::int32_t measured = 0;    ///< sample points with enough neighbors
  std::int32_t sampled = 0;     ///< sample points tried
  double reach = 0.0;           ///< median width of the last balls: radius, or the farthest kept neighbor where the point cap cut a ball
  bool settled = false;         ///< most balls measured and reach at least radius_sigmas sigmas: the spread stopped growing with the ball
};

/// For each sample point, the spread of its neighbors (within radius) along their least
/// principal axis: on a flat, noise-free surface it is zero, with Gaussian noise of sigma it is
/// sigma. The quantile of those spreads is the estimate; while the radius is below
/// radius_sigmas estimated sigmas it doubles and the estimate is taken again (at most 5 times).
/// Curved parts only add spread, so quantile < 0.5 keeps them out as long as a quarter of the
/// surface is flat at the radius's scale (a floor, a box's faces). On points that fill a volume
/// the spread keeps up with the ball (a fifth of its width and more) and the estimate never
/// settles. Throws Error for fewer than 3 points, non-finite positions or bad options.
NoiseEstimate estimate_noise(const Points& positions, const NoiseEstimationOptions& options);

}  // namespace infermod
