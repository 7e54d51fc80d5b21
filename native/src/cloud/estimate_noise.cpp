#include "infermod/cloud/estimate_noise.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "cloud/detail/check_positions.h"
#include "cloud/detail/neighborhood_scatter.h"
#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/base/random.h"

namespace infermod {
namespace {

/// Points a ball keeps, the nearest: the radius doubles until the noise fits in it, and on a
/// cloud that is no surface (random points in a volume) the last ball held 53,000 points per
/// sample. The densest harness scene (s60, 640,000 points) holds at most 1,832 in a 4 cm ball and
/// 6,909 in 8 cm (docs/robustness.md), so surfaces are measured as before.
constexpr int kMaxBallPoints = 8192;

// Standard deviation of the neighbors along their least principal axis, or -1 for too few.
double normal_spread(const Points& positions, const Indices& neighbors, std::int32_t min_neighbors) {
  if (static_cast<std::int32_t>(neighbors.size()) < min_neighbors) return -1.0;
  const Eigen::Matrix3d cov = detail::neighborhood_scatter(positions, neighbors) / static_cast<double>(neighbors.size() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
}

// How wide a ball really was: its radius, unless the point cap kept only the nearest points.
double ball_reach(const Points& positions, std::int32_t center, const Indices& neighbors, double radius) {
  if (static_cast<int>(neighbors.size()) < kMaxBallPoints) return radius;
  double far2 = 0.0;
  for (const std::int32_t j : neighbors) far2 = std::max(far2, static_cast<double>((positions.row(j) - positions.row(center)).squaredNorm()));
  return std::sqrt(far2);
}

double quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

NoiseEstimate estimate_noise(const Points& positions, const NoiseEstimationOptions& o) {
  INFERMOD_CHECK(positions.rows() >= 3, "estimate_noise: need at least 3 points, got " << positions.rows());
  INFERMOD_CHECK(o.radius > 0.0 && std::isfinite(o.radius), "estimate_noise: radius must be > 0, got " << o.radius);
  INFERMOD_CHECK(o.quantile > 0.0 && o.quantile < 1.0, "estimate_noise: quantile must be in (0, 1), got " << o.quantile);
  INFERMOD_CHECK(o.samples >= 1 && o.min_neighbors >= 4 && o.radius_sigmas > 0.0, "estimate_noise: bad options");
  detail::check_finite_positions(positions, "estimate_noise");
  const KdTree tree(positions);
  const auto n = static_cast<std::int32_t>(positions.rows());
  std::vector<std::int32_t> sample;
  Rng rng(o.seed);
  for (std::int32_t k = 0; k < std::min(n, o.samples); ++k)
    sample.push_back(n <= o.samples ? k : static_cast<std::int32_t>(rng.next() % static_cast<std::uint64_t>(n)));
  NoiseEstimate est;
  est.radius = o.radius;
  est.sampled = static_cast<std::int32_t>(sample.size());
  for (int round = 0;; ++round) {
    std::vector<double> spread(sample.size()), reach(sample.size());
    tbb::parallel_for(std::size_t{0}, sample.size(), [&](std::size_t k) {
      const Indices ball = tree.radius(positions.row(sample[k]).transpose(), static_cast<float>(est.radius), kMaxBallPoints);
      spread[k] = normal_spread(positions, ball, o.min_neighbors);
      reach[k] = ball_reach(positions, sample[k], ball, est.radius);
    });
    std::vector<double> measured_reach;
    for (std::size_t k = 0; k < sample.size(); ++k)
      if (spread[k] >= 0.0) measured_reach.push_back(reach[k]);
    spread.erase(std::remove_if(spread.begin(), spread.end(), [](double s) { return s < 0.0; }), spread.end());
    est.measured = static_cast<std::int32_t>(spread.size());
    est.sigma = spread.empty() ? 0.0 : quantile(spread, o.quantile);
    est.reach = measured_reach.empty() ? est.radius : quantile(measured_reach, 0.5);
    // Too few neighbors in most balls also means a ball narrower than the noise (the points
    // spread through a slab), or a sparse cloud.
    est.settled = 2 * est.measured >= est.sampled && est.reach >= o.radius_sigmas * est.sigma;
    if (est.settled || round == 5) break;
    // A ball narrower than the noise caps the spread near a quarter of its radius: double it.
    est.radius *= 2.0;
  }
  return est;
}

}  // namespace infermod
