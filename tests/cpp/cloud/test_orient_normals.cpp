#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"
#include "infermod/base/error.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

// Fraction of points whose normal points away from center.
double fraction_outward(const Points& p, const Points& n, const Eigen::Vector3f& center) {
  int out = 0;
  for (int i = 0; i < p.rows(); ++i) out += n.row(i).dot(p.row(i) - center.transpose()) > 0.0f;
  return double(out) / double(p.rows());
}

Points randomly_flipped(const Points& n, unsigned seed) {
  std::mt19937 rng(seed);
  Points out = n;
  for (int i = 0; i < out.rows(); ++i)
    if (rng() & 1u) out.row(i) *= -1.0f;
  return out;
}

// Uniform samples of the surface of the cube [-1, 1]^3, each face equally.
Points cube_surface(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) {
    const int face = i % 6;
    Eigen::Vector3f q(u(rng), u(rng), u(rng));
    q[face / 2] = face % 2 ? 1.0f : -1.0f;
    p.row(i) = q.transpose();
  }
  return p;
}

}  // namespace

TEST(Orient, EstimatedSphereNormalsPointOutward) {
  const PointCloud s = test::sphere_cloud(20000);
  const Points n = orient_normals_by_propagation(s.positions, estimate_normals(s.positions));
  EXPECT_GT(fraction_outward(s.positions, n, Eigen::Vector3f::Zero()), 0.99);
}

TEST(Orient, InwardNormalsOfAnOffCenterSphereAreTurnedOutward) {
  // All normals start inward: a consistent field, so only the seed rule can fix it.
  const Eigen::Vector3f center(30, -20, 12);
  const PointCloud s = test::sphere_cloud(20000, 3.0f, center, 5);
  const Points inward = -s.normals;
  const Points n = orient_normals_by_propagation(s.positions, inward);
  EXPECT_GT(fraction_outward(s.positions, n, center), 0.99);
  const Points estimated = orient_normals_by_propagation(s.positions, estimate_normals(s.positions));
  EXPECT_GT(fraction_outward(s.positions, estimated, center), 0.99);
}

TEST(Orient, RandomSignsOnTwoDisjointSpheresAreMadeOutwardPerComponent) {
  const PointCloud a = test::sphere_cloud(10000, 1.0f, Eigen::Vector3f(0, 0, 0), 7);
  const PointCloud b = test::sphere_cloud(10000, 0.5f, Eigen::Vector3f(4, 1, 0), 8);
  Points p(20000, 3), truth(20000, 3);
  p << a.positions, b.positions;
  truth << a.normals, b.normals;
  const Points n = orient_normals_by_propagation(p, randomly_flipped(truth, 9));
  EXPECT_GT(fraction_outward(a.positions, n.topRows(10000), Eigen::Vector3f(0, 0, 0)), 0.99);
  EXPECT_GT(fraction_outward(b.positions, n.bottomRows(10000), Eigen::Vector3f(4, 1, 0)), 0.99);
  // Only signs change.
  for (int i = 0; i < n.rows(); ++i) EXPECT_NEAR(std::abs(n.row(i).dot(truth.row(i))), 1.0f, 1e-6f);
}

TEST(Orient, CubeWithSharpEdgesPointsOutward) {
  const Points p = cube_surface(30000, 11);
  const Points n = orient_normals_by_propagation(p, estimate_normals(p));
  EXPECT_GT(fraction_outward(p, n, Eigen::Vector3f::Zero()), 0.99);
}

TEST(Orient, PropagationDoesNotDependOnThreadCount) {
  const PointCloud s = test::sphere_cloud(20000);
  const Points start = randomly_flipped(s.normals, 3);
  Points one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = orient_normals_by_propagation(s.positions, start);
  }
  EXPECT_TRUE(one == orient_normals_by_propagation(s.positions, start));
}

TEST(Orient, TowardsViewpointMakesEveryNormalFaceIt) {
  const PointCloud s = test::sphere_cloud(5000, 1.0f, Eigen::Vector3f::Zero(), 13);
  const Eigen::Vector3f viewpoint(0.2f, -0.1f, 5.0f);
  const Points start = randomly_flipped(s.normals, 14);
  const Points n = orient_normals_towards(s.positions, start, viewpoint);
  for (int i = 0; i < n.rows(); ++i) {
    EXPECT_GE(n.row(i).dot(viewpoint.transpose() - s.positions.row(i)), 0.0f) << "point " << i;
    EXPECT_EQ(std::abs(n(i, 0)), std::abs(start(i, 0)));
  }
  // From inside the sphere every normal turns inward.
  const Points inside = orient_normals_towards(s.positions, start, Eigen::Vector3f::Zero());
  EXPECT_LT(fraction_outward(s.positions, inside, Eigen::Vector3f::Zero()), 0.001);
}

TEST(Orient, BadInputThrows) {
  const PointCloud s = test::sphere_cloud(100);
  EXPECT_THROW(orient_normals_by_propagation(s.positions, s.normals.topRows(99)), Error);
  EXPECT_THROW(orient_normals_towards(s.positions, s.normals.topRows(99), Eigen::Vector3f::Zero()), Error);
  EXPECT_THROW(orient_normals_by_propagation(s.positions, s.normals, {0}), Error);
  Points bad = s.normals;
  bad(5, 0) = std::nanf("");
  EXPECT_THROW(orient_normals_by_propagation(s.positions, bad), Error);
  EXPECT_EQ(orient_normals_by_propagation(Points(), Points()).rows(), 0);
}

TEST(Orient, CancellationThrowsCancelled) {
  struct Cancelling : Progress {
    bool cancelled() override { return true; }
  } cancelling;
  const PointCloud s = test::sphere_cloud(1000);
  EXPECT_THROW(orient_normals_by_propagation(s.positions, s.normals, {}, cancelling), Cancelled);
}
