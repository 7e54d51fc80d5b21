#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "infermod/surface/mls_project.h"
#include "infermod/surface/sample_spacing.h"
#include "surface/surface_test_helpers.h"
#include "test_helpers.h"

namespace infermod {
namespace {

using test::error_message;

// A jittered grid on the plane z = 0 with normals +z.
PointCloud plane_samples(int side, float step) {
  PointCloud c;
  c.positions.resize(side * side, 3);
  c.normals.resize(side * side, 3);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const int r = i * side + j;
      c.positions.row(r) << i * step + 0.1f * step * std::sin(7.0f * r), j * step + 0.1f * step * std::cos(5.0f * r), 0.0f;
      c.normals.row(r) << 0.0f, 0.0f, 1.0f;
    }
  return c;
}

TEST(MlsSpacing, UniformSphereSpacingIsSqrtOfAreaPerPoint) {
  const PointCloud s = test::sphere_cloud(20000);
  const float expected = std::sqrt(4.0f * static_cast<float>(M_PI) / 20000.0f);
  EXPECT_NEAR(sample_spacing(s.positions), expected, 0.15f * expected);
}

TEST(MlsProject, PlaneIsReproducedExactlyAlongItsNormal) {
  // On a plane every sample plane coincides, so the minimum of Eq. B.10 along the normal line
  // is the plane itself, whatever the weights: queries above and below land on z = 0 and keep x, y.
  const PointCloud c = plane_samples(30, 0.1f);
  Points q(4, 3);
  q << 1.5f, 1.5f, 0.05f, 1.2f, 1.7f, -0.08f, 1.0f, 1.0f, 0.0f, 2.0f, 1.3f, 0.12f;
  MlsOptions o;
  const MlsResult r = mls_project(c.positions, c.normals, q, o);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.points(i, 2), 0.0f, 1e-4f) << "query " << i;
    EXPECT_NEAR(r.points(i, 0), q(i, 0), 1e-4f);
    EXPECT_NEAR(r.points(i, 1), q(i, 1), 1e-4f);
    EXPECT_NEAR(r.normals(i, 2), 1.0f, 1e-5f);
  }
  EXPECT_EQ(r.not_converged, 0u);
}

TEST(MlsProject, NoisySphereSamplesMoveOntoTheSphere) {
  const PointCloud s = test::noisy_sphere(20000, 0.01f);
  const MlsResult r = mls_project(s.positions, s.normals);
  double before = 0, after = 0, bias = 0;
  float worst = 0, worst_normal = 1;
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i) {
    before += std::pow(s.positions.row(i).norm() - 1.0, 2);
    const float e = std::fabs(r.points.row(i).norm() - 1.0f);
    after += e * e;
    bias += r.points.row(i).norm() - 1.0f;
    worst = std::max(worst, e);
    worst_normal = std::min(worst_normal, r.normals.row(i).dot(r.points.row(i).normalized()));
  }
  const double rms_before = std::sqrt(before / s.positions.rows()), rms_after = std::sqrt(after / s.positions.rows());
  EXPECT_GT(rms_before, 0.008);  // the fixture really is noisy
  // Noise of 1% is averaged down to a quarter of it, with a small systematic offset (the
  // kernel's smoothing of the curvature) and no outliers left beyond 1.5%.
  EXPECT_LT(rms_after, 0.3 * rms_before);
  EXPECT_LT(std::fabs(bias / s.positions.rows()), 0.002);
  EXPECT_LT(worst, 0.015f);
  EXPECT_GT(worst_normal, 0.99f);
  EXPECT_GT(r.h, 0.0f);
  EXPECT_NEAR(r.h, MlsOptions{}.h_factor * r.spacing, 1e-6f);
  EXPECT_LE(r.mean_iterations, 4.0);
  EXPECT_LT(r.not_converged, 20000u / 100u);
}

TEST(MlsProject, ExplicitKernelWidthIsUsed) {
  const PointCloud s = test::noisy_sphere(2000, 0.0f);
  MlsOptions o;
  o.h = 0.2f;
  const MlsResult r = mls_project(s.positions, s.normals, o);
  EXPECT_EQ(r.h, 0.2f);
  EXPECT_EQ(r.spacing, 0.0f);
}

TEST(MlsProject, SameInputGivesIdenticalOutput) {
  const PointCloud s = test::noisy_sphere(5000, 0.01f);
  const MlsResult a = mls_project(s.positions, s.normals);
  const MlsResult b = mls_project(s.positions, s.normals);
  EXPECT_TRUE(a.points == b.points);
  EXPECT_TRUE(a.normals == b.normals);
}

TEST(MlsProject, DegenerateInputsGiveClearErrors) {
  const PointCloud s = test::noisy_sphere(100, 0.0f);
  Points few = s.positions.topRows(9), few_n = s.normals.topRows(9);
  EXPECT_NE(error_message([&] { mls_project(few, few_n); }).find("at least 10 samples"), std::string::npos);

  Points line(50, 3), line_n(50, 3);
  for (int i = 0; i < 50; ++i) {
    line.row(i) << 0.1f * i, 0.2f * i, -0.05f * i;
    line_n.row(i) << 0.0f, 0.0f, 1.0f;
  }
  EXPECT_NE(error_message([&] { mls_project(line, line_n); }).find("lie on one line"), std::string::npos);

  Points nan = s.positions;
  nan(17, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(error_message([&] { mls_project(nan, s.normals); }).find("sample 17 has a NaN"), std::string::npos);

  Points zero_n = s.normals;
  zero_n.row(23).setZero();
  EXPECT_NE(error_message([&] { mls_project(s.positions, zero_n); }).find("normal 23 is zero"), std::string::npos);

  Points short_n = s.normals.topRows(99);
  EXPECT_NE(error_message([&] { mls_project(s.positions, short_n); }).find("99 normals for 100 samples"), std::string::npos);

  MlsOptions bad;
  bad.c = -1.0f;
  EXPECT_NE(error_message([&] { mls_project(s.positions, s.normals, bad); }).find("c must be >= 0"), std::string::npos);
}

TEST(MlsProject, CancellationThrowsCancelled) {
  struct Cancel : Progress {
    bool cancelled() override { return true; }
  } cancel;
  const PointCloud s = test::noisy_sphere(200, 0.0f);
  EXPECT_THROW(mls_project(s.positions, s.normals, MlsOptions{}, cancel), Cancelled);
}

}  // namespace
}  // namespace infermod
