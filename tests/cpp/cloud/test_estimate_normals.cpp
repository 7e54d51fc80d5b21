#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <thread>

#include "infermod/cloud/estimate_normals.h"
#include "infermod/base/error.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

// A jittered grid on z = 0: x and y vary, z is exactly 0.
Points jittered_plane(int side, float spacing, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.3f * spacing, 0.3f * spacing);
  Points p(side * side, 3);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) p.row(i * side + j) << i * spacing + jitter(rng), j * spacing + jitter(rng), 0.0f;
  return p;
}

class CancelAfter : public Progress {
 public:
  explicit CancelAfter(int calls) : remaining_(calls) {}
  void report(double fraction, const std::string& message) override {
    EXPECT_EQ(std::this_thread::get_id(), caller_) << "report() from a worker thread";
    EXPECT_GE(fraction, last_);
    EXPECT_LE(fraction, 1.0);
    EXPECT_EQ(message, "estimating normals");
    last_ = fraction;
    ++reports;
  }
  bool cancelled() override { return remaining_-- <= 0; }
  int reports = 0;

 private:
  int remaining_;
  double last_ = 0.0;
  std::thread::id caller_ = std::this_thread::get_id();
};

}  // namespace

TEST(Normals, JitteredPlaneGivesPlusOrMinusZ) {
  const Points p = jittered_plane(60, 0.01f, 1);
  const Points n = estimate_normals(p);
  ASSERT_EQ(n.rows(), p.rows());
  for (int i = 0; i < n.rows(); ++i) {
    EXPECT_NEAR(std::abs(n(i, 2)), 1.0f, 1e-3f) << "point " << i;
    EXPECT_NEAR(n(i, 0), 0.0f, 1e-3f);
    EXPECT_NEAR(n(i, 1), 0.0f, 1e-3f);
  }
}

TEST(Normals, TiltedPlaneFarFromOriginUsesPreciseCovariance) {
  // Plane through (200, -300, 100) with normal (1, 2, 2)/3: float sums of raw squared
  // coordinates would cancel catastrophically here.
  const Eigen::Vector3f normal = Eigen::Vector3f(1, 2, 2) / 3.0f;
  const Eigen::Vector3f u = Eigen::Vector3f(2, -1, 0).normalized();
  const Eigen::Vector3f v = normal.cross(u);
  const Eigen::Vector3f origin(200, -300, 100);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> coord(0.0f, 2.0f);
  Points p(4000, 3);
  for (int i = 0; i < p.rows(); ++i) p.row(i) = (origin + coord(rng) * u + coord(rng) * v).transpose();
  const Points n = estimate_normals(p, {12});
  for (int i = 0; i < n.rows(); ++i) EXPECT_GT(std::abs(n.row(i).dot(normal.transpose())), 1.0f - 1e-3f) << "point " << i;
}

TEST(Normals, SphereNormalsAreRadialAndUnit) {
  const PointCloud s = test::sphere_cloud(20000, 2.0f, Eigen::Vector3f(1, 2, 3));
  const Points n = estimate_normals(s.positions, {16});
  int good = 0;
  for (int i = 0; i < n.rows(); ++i) {
    EXPECT_NEAR(n.row(i).norm(), 1.0f, 1e-5f);
    good += std::abs(n.row(i).dot(s.normals.row(i))) > 0.99f;
  }
  EXPECT_GT(good, 0.99 * n.rows());
}

TEST(Normals, ResultDoesNotDependOnThreadCount) {
  const PointCloud s = test::sphere_cloud(30000);
  Points one, many;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = estimate_normals(s.positions);
  }
  many = estimate_normals(s.positions);
  EXPECT_TRUE(one == many);
}

TEST(Normals, BadParametersThrow) {
  const Points p = jittered_plane(5, 0.1f, 3);
  try {
    estimate_normals(p, {2});
    FAIL() << "k = 2 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "estimate_normals: k must be >= 3, got 2");
  }
  EXPECT_THROW(estimate_normals(p.topRows(2)), Error);
  Points bad = p;
  bad(3, 1) = std::nanf("");
  EXPECT_THROW(estimate_normals(bad), Error);
  // k beyond the point count uses every point rather than failing.
  EXPECT_EQ(estimate_normals(p.topRows(4), {16}).rows(), 4);
}

TEST(Normals, CancellationThrowsCancelled) {
  const Points p = jittered_plane(10, 0.1f, 4);
  CancelAfter at_once(0);
  EXPECT_THROW(estimate_normals(p, {}, at_once), Cancelled);

  // Cancelled between chunks of a larger cloud, after a few reports from the calling thread.
  const PointCloud s = test::sphere_cloud(200000);
  CancelAfter later(2);
  EXPECT_THROW(estimate_normals(s.positions, {}, later), Cancelled);
  EXPECT_EQ(later.reports, 3);
}
