// Adaptive-neighborhood normals against analytic surfaces: a sparse can on a floor (where the
// fixed 16 nearest points of a point on the can reach onto the floor), a sphere, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "infermod/cloud/estimate_adaptive_normals.h"
#include "infermod/cloud/estimate_normals.h"
#include "infermod/base/error.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

/// Uniform random points, one per spacing^2 of area, on a 0.4 m square floor (z = 0) with a
/// can (radius 3.3 cm, height 10 cm, side and lid) standing at the origin, with their exact
/// normals; the first `can` rows are on the can's side.
struct CanOnFloor {
  Points positions, normals;
  Eigen::Index can = 0;
};

CanOnFloor sparse_can_on_floor(float spacing, unsigned seed) {
  const float r = 0.033f, h = 0.1f, pi = 3.14159265f;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> p, n;
  const auto side = static_cast<int>(2 * pi * r * h / (spacing * spacing));
  for (int i = 0; i < side; ++i) {
    const float a = 2 * pi * u(rng);
    p.emplace_back(r * std::cos(a), r * std::sin(a), h * u(rng));
    n.emplace_back(std::cos(a), std::sin(a), 0.0f);
  }
  const auto lid = static_cast<int>(pi * r * r / (spacing * spacing));
  for (int i = 0; i < lid; ++i) {
    const float a = 2 * pi * u(rng), d = r * std::sqrt(u(rng));
    p.emplace_back(d * std::cos(a), d * std::sin(a), h);
    n.emplace_back(0.0f, 0.0f, 1.0f);
  }
  const auto floor = static_cast<int>(0.16f / (spacing * spacing));
  for (int i = 0; i < floor; ++i) {
    const Eigen::Vector3f q(0.4f * u(rng) - 0.2f, 0.4f * u(rng) - 0.2f, 0.0f);
    if (q.head<2>().norm() < r) continue;  // under the can
    p.push_back(q);
    n.emplace_back(0.0f, 0.0f, 1.0f);
  }
  CanOnFloor c;
  c.can = side;
  c.positions.resize(static_cast<Eigen::Index>(p.size()), 3);
  c.normals.resize(static_cast<Eigen::Index>(p.size()), 3);
  for (std::size_t i = 0; i < p.size(); ++i) c.positions.row(static_cast<Eigen::Index>(i)) = p[i].transpose(), c.normals.row(static_cast<Eigen::Index>(i)) = n[i].transpose();
  return c;
}

/// Fraction of rows [begin, end) whose estimate is within degrees of the truth, either sign.
double share_within(const Points& estimate, const Points& truth, Eigen::Index begin, Eigen::Index end, double degrees) {
  const double c = std::cos(degrees * 3.14159265358979 / 180.0);
  int good = 0;
  for (Eigen::Index i = begin; i < end; ++i) good += std::abs(estimate.row(i).dot(truth.row(i))) >= c;
  return static_cast<double>(good) / static_cast<double>(end - begin);
}

}  // namespace

TEST(AdaptiveNormals, SparseCanOnAFloorKeepsItsOwnSurface) {
  // 1 cm spacing: about 200 points on the can, as on the harness's 12.5%-density scan. Over
  // five layouts k = 16 puts 68% of the can's side within 10 degrees, the adaptive sizes 81%.
  double fixed_can = 0.0, adaptive_can = 0.0, adaptive_floor = 0.0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const CanOnFloor s = sparse_can_on_floor(0.01f, seed);
    const Points fixed = estimate_normals(s.positions);
    const Points adaptive = estimate_adaptive_normals(s.positions);
    ASSERT_EQ(adaptive.rows(), s.positions.rows());
    for (Eigen::Index i = 0; i < adaptive.rows(); ++i) ASSERT_NEAR(adaptive.row(i).norm(), 1.0f, 1e-5f);
    fixed_can += share_within(fixed, s.normals, 0, s.can, 10.0) / 3;
    adaptive_can += share_within(adaptive, s.normals, 0, s.can, 10.0) / 3;
    adaptive_floor += share_within(adaptive, s.normals, s.can, s.positions.rows(), 10.0) / 3;
  }
  EXPECT_GT(adaptive_can, fixed_can + 0.07) << "can side within 10 degrees: adaptive " << adaptive_can << ", k = 16 " << fixed_can;
  EXPECT_GT(adaptive_floor, 0.95);  // the floor stays a plane
}

TEST(AdaptiveNormals, DenseSphereIsRadial) {
  const PointCloud c = test::sphere_cloud(4000, 1.0f);
  const Points n = estimate_adaptive_normals(c.positions);
  EXPECT_GT(share_within(n, c.normals, 0, n.rows(), 5.0), 0.99);
}

TEST(AdaptiveNormals, BadInputGivesClearErrors) {
  const PointCloud c = test::sphere_cloud(100);
  AdaptiveNormalOptions o;
  o.sizes = {};
  EXPECT_THROW(estimate_adaptive_normals(c.positions, o), Error);
  o.sizes = {2, 8};
  EXPECT_THROW(estimate_adaptive_normals(c.positions, o), Error);
  o = {};
  o.min_line_ratio = 1.0;
  EXPECT_THROW(estimate_adaptive_normals(c.positions, o), Error);
  EXPECT_THROW(estimate_adaptive_normals(c.positions.topRows(2)), Error);
  Points bad = c.positions;
  bad(7, 1) = std::nanf("");
  try {
    estimate_adaptive_normals(bad);
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("point 7"), std::string::npos) << e.what();
  }
}
