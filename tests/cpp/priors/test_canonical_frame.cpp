#include <Eigen/Geometry>
#include <random>

#include "infermod/base/error.h"
#include "infermod/priors/canonical_frame.h"
#include "infermod/priors/moment_signature.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

/// An asymmetric blob: anisotropic Gaussian with a skewed tail along each axis.
PointsD blob(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::exponential_distribution<double> e(1.0);
  PointsD p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << 3.0 * g(rng) + e(rng), 1.5 * g(rng) + 0.5 * e(rng), 0.3 * g(rng) + 0.2 * e(rng);
  return p;
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

}  // namespace

TEST(CanonicalFrame, NormalizedPointsAreCenteredAlignedAndUnitExtent) {
  const PointsD p = blob(300, 2);
  const CanonicalFrame f = canonical_frame(p);
  EXPECT_NEAR(f.rotation.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((f.rotation * f.rotation.transpose()).isIdentity(1e-12));
  const PointsD q = apply_frame(f, p);
  EXPECT_LT(q.colwise().mean().norm(), 1e-12);
  const Eigen::Matrix3d cov = q.transpose() * q / q.rows();
  EXPECT_LT(std::abs(cov(0, 1)) + std::abs(cov(0, 2)) + std::abs(cov(1, 2)), 1e-12);
  EXPECT_GT(cov(0, 0), cov(1, 1));
  EXPECT_GT(cov(1, 1), cov(2, 2));
  EXPECT_NEAR(q.col(0).cwiseAbs().maxCoeff(), 1.0, 1e-12);
  // Sign rule: positive skew along the first two axes.
  EXPECT_GT(q.col(0).array().cube().sum(), 0);
  EXPECT_GT(q.col(1).array().cube().sum(), 0);
  // matrix(), apply() and unapply() agree.
  const Eigen::Vector3d x = p.row(17).transpose();
  EXPECT_TRUE((f.matrix() * x.homogeneous()).head<3>().isApprox(f.apply(x), 1e-12));
  EXPECT_TRUE(f.unapply(f.apply(x)).isApprox(x, 1e-12));
}

TEST(CanonicalFrame, FollowsTheShapeUnderSimilarity) {
  std::mt19937 rng(9);
  const PointsD p = blob(200, 4);
  const Eigen::Matrix3d r = random_rotation(rng);
  const double s = 3.7;
  const Eigen::Vector3d t(10, -4, 2.5);
  const PointsD moved = ((s * p * r.transpose()).rowwise() + t.transpose());
  const PointsD a = apply_frame(canonical_frame(p), p), b = apply_frame(canonical_frame(moved), moved);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(CanonicalFrame, DegenerateSets) {
  EXPECT_THROW(canonical_frame(PointsD(0, 3)), Error);
  PointsD one(3, 3);
  one << 1, 2, 3, 1, 2, 3, 1, 2, 3;
  const CanonicalFrame f = canonical_frame(one);
  EXPECT_TRUE(f.rotation.isIdentity());
  EXPECT_EQ(f.scale, 1.0);
  EXPECT_TRUE(f.apply(Eigen::Vector3d(1, 2, 3)).isZero());
}

TEST(MomentSignature, CountOrderAndHandValues) {
  EXPECT_EQ(moment_count(5), 55);
  const auto e = moment_exponents(2);
  ASSERT_EQ(e.size(), 9u);
  EXPECT_EQ(e[0], (std::array<int, 3>{1, 0, 0}));
  EXPECT_EQ(e[2], (std::array<int, 3>{0, 0, 1}));
  EXPECT_EQ(e[3], (std::array<int, 3>{2, 0, 0}));
  EXPECT_EQ(e[8], (std::array<int, 3>{0, 0, 2}));
  // Points (1, 2, 0) and (-1, 0, 2): m100 = 0, m010 = 1, m001 = 1, m200 = 1, m110 = (2 + 0)/2 = 1,
  // m101 = (0 - 2)/2 = -1, m020 = 2, m011 = 0, m002 = 2.
  PointsD p(2, 3);
  p << 1, 2, 0, -1, 0, 2;
  const Eigen::VectorXd sig = moment_signature(p, 2);
  Eigen::VectorXd want(9);
  want << 0, 1, 1, 1, 1, -1, 2, 0, 2;
  EXPECT_LT((sig - want).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(signature_distance(sig, want), 0.0);
  EXPECT_DOUBLE_EQ(signature_distance(Eigen::Vector2d(1, 2), Eigen::Vector2d(4, -2)), 25.0);  // Eq. 3.4
  EXPECT_THROW(moment_signature(p, 0), Error);
  EXPECT_THROW(signature_distance(Eigen::Vector2d(1, 2), Eigen::Vector3d(1, 2, 3)), Error);
}
