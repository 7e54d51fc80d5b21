// Noise measurement and the noise-robust normal and position steps, against analytic shapes.
#include <gtest/gtest.h>

#include <random>

#include "../test_helpers.h"
#include "infermod/cloud/estimate_noise.h"
#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/cloud/project_to_local_planes.h"
#include "infermod/base/error.h"

namespace infermod {
namespace {

using test::noisy_plane;

TEST(EstimateNoise, RecoversTheSigmaOfANoisyPlane) {
  NoiseEstimationOptions o;
  o.radius = 0.01;  // far narrower than the noise: the radius has to grow
  for (const double sigma : {0.002, 0.01, 0.02}) {
    const NoiseEstimate e = estimate_noise(noisy_plane(60000, sigma), o);
    EXPECT_NEAR(e.sigma, sigma, 0.15 * sigma) << "sigma " << sigma;
    EXPECT_GE(e.radius, o.radius_sigmas * e.sigma);
  }
}

TEST(EstimateNoise, PointsFillingAVolumeNeverSettle) {
  // Uniform points in a unit cube: in any ball the spread along the least axis is about 0.45 of
  // the ball's radius (a uniform ball's variance per axis is r^2 / 5; less in the balls the
  // cube's faces cut), so no ball is ever five spreads wide. A plane with as many points, with
  // noise, settles.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Points cube(50000, 3);
  for (Eigen::Index i = 0; i < cube.rows(); ++i) cube.row(i) << u(rng), u(rng), u(rng);
  NoiseEstimationOptions o;
  o.radius = 0.02;
  const NoiseEstimate v = estimate_noise(cube, o);
  EXPECT_FALSE(v.settled);
  EXPECT_EQ(v.measured, v.sampled) << "every ball was full: not a sparse cloud";
  EXPECT_GT(v.sigma, 0.2 * v.reach);
  EXPECT_LT(v.reach, v.radius) << "the point cap cut the widest balls";
  const NoiseEstimate p = estimate_noise(noisy_plane(50000, 0.01), o);
  EXPECT_TRUE(p.settled);
  EXPECT_NEAR(p.sigma, 0.01, 0.0015);
}

TEST(EstimateNoise, CleanCurvedSurfaceMeasuresAlmostNothing) {
  // A clean sphere of radius 1 sampled densely: the spread within 0.05 is curvature only
  // (about 0.05^2 / 2 / sqrt(12) along the normal).
  NoiseEstimationOptions o;
  o.radius = 0.05;
  const NoiseEstimate e = estimate_noise(test::sphere_cloud(200000).positions, o);
  EXPECT_LT(e.sigma, 0.001);
  EXPECT_EQ(e.radius, 0.05);
}

TEST(EstimateNoise, BadInputIsAnError) {
  NoiseEstimationOptions o;
  EXPECT_THROW(estimate_noise(noisy_plane(100, 0.01), o), Error);  // radius 0
  o.radius = 0.1;
  EXPECT_THROW(estimate_noise(Points(2, 3), o), Error);
  Points p = noisy_plane(100, 0.01);
  p(5, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(estimate_noise(p, o), Error);
}

TEST(ProjectToLocalPlanes, RemovesMostOfAPlanesNoise) {
  const double sigma = 0.01;
  const Points p = noisy_plane(40000, sigma);
  Points up(p.rows(), 3);
  up.rowwise() = Eigen::RowVector3f(0, 0, 1);
  const auto rms_height = [](const Points& x) { return std::sqrt(x.col(2).cast<double>().squaredNorm() / x.rows()); };
  // Each point lands on its neighbors' mean height. The ball around a point far off the plane
  // holds more neighbors on its own side, so a narrow ball removes less of the noise.
  const double at3 = rms_height(project_to_local_planes(p, up, 3 * sigma)), at6 = rms_height(project_to_local_planes(p, up, 6 * sigma));
  EXPECT_LT(at3, 0.4 * sigma);
  EXPECT_LT(at6, 0.6 * at3);
  const Points q = project_to_local_planes(p, up, 3 * sigma);
  // Points move along their normals only.
  EXPECT_EQ((q.leftCols(2) - p.leftCols(2)).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_THROW(project_to_local_planes(p, up, 0.0), Error);
}

/// Counts progress reports and reports cancellation from the given poll on.
class CancelFromPoll : public Progress {
 public:
  explicit CancelFromPoll(int polls) : remaining_(polls) {}
  void report(double, const std::string&) override { ++reports; }
  bool cancelled() override { return remaining_-- <= 0; }
  int reports = 0;

 private:
  int remaining_;
};

TEST(ProjectToLocalPlanes, PollsCancellationBetweenChunks) {
  // The time limit of Reconstruct reaches the noise pass through these polls: on a cloud that
  // is no surface one pass takes minutes.
  const double sigma = 0.01;
  const Points p = noisy_plane(40000, sigma);
  Points up(p.rows(), 3);
  up.rowwise() = Eigen::RowVector3f(0, 0, 1);
  CancelFromPoll at_once(0);
  EXPECT_THROW(project_to_local_planes(p, up, 3 * sigma, 1024, at_once), Cancelled);
  EXPECT_EQ(at_once.reports, 1);
  CancelFromPoll second_chunk(1);
  EXPECT_THROW(project_to_local_planes(p, up, 3 * sigma, 1024, second_chunk), Cancelled);
  EXPECT_EQ(second_chunk.reports, 2);
  // Polled, not cancelled: the same points as without progress (40,000 points are 3 chunks).
  CancelFromPoll never(1000);
  EXPECT_EQ(project_to_local_planes(p, up, 3 * sigma, 1024, never), project_to_local_planes(p, up, 3 * sigma));
  EXPECT_EQ(never.reports, 3);
}

TEST(EstimateNormals, WiderRadiusAveragesNoiseOut) {
  const Points p = noisy_plane(40000, 0.005);
  const auto mean_error_degrees = [](const Points& n) {
    double sum = 0;
    for (Eigen::Index i = 0; i < n.rows(); ++i) sum += std::acos(std::min(1.0f, std::abs(n(i, 2))));
    return sum / n.rows() * 180 / 3.14159265358979;
  };
  NormalEstimationOptions k16, wide;
  wide.radius = 0.03;
  const double narrow_error = mean_error_degrees(estimate_normals(p, k16)), wide_error = mean_error_degrees(estimate_normals(p, wide));
  EXPECT_GT(narrow_error, 20.0);
  EXPECT_LT(wide_error, 5.0);
}

TEST(OrientNormalsLike, TakesTheSignOfTheNeighborsGivenNormals) {
  const PointCloud s = test::sphere_cloud(5000);
  Points flipped = s.normals;
  for (Eigen::Index i = 0; i < flipped.rows(); i += 2) flipped.row(i) *= -1.0f;
  // The given normals are mostly outward: a tenth point inward. Agreeing with each one's own
  // given normal would leave 500 wrong; agreeing with the sum of 16 leaves a point only when 8
  // of its 16 are wrong (binomially, under one in the whole sphere).
  Points given = s.normals;
  for (Eigen::Index i = 0; i < given.rows(); i += 10) given.row(i) *= -1.0f;
  const Points out = orient_normals_like(s.positions, flipped, given);
  int wrong = 0;
  for (Eigen::Index i = 0; i < out.rows(); ++i) wrong += out.row(i).dot(s.normals.row(i)) < 0.99f;
  EXPECT_LE(wrong, 5);
}

}  // namespace
}  // namespace infermod
