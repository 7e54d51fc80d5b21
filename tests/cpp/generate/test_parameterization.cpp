// Polyline frames (rotation-minimizing by double reflection) and the curve generators.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <set>

#include "infermod/base/error.h"
#include "infermod/generate/parameterization.h"

namespace infermod {
namespace {

PointsD pts(std::initializer_list<std::array<double, 3>> p) {
  PointsD m(static_cast<Eigen::Index>(p.size()), 3);
  Eigen::Index i = 0;
  for (const auto& q : p) m.row(i++) << q[0], q[1], q[2];
  return m;
}

/// Walks a merged axis-aligned grid polyline cell by cell; returns the visited cells.
std::vector<std::array<long, 3>> cells_of(const PointsD& p, double step) {
  std::vector<std::array<long, 3>> out;
  auto cell = [&](const Eigen::Vector3d& x) {
    return std::array<long, 3>{std::lround(x.x() / step), std::lround(x.y() / step), std::lround(x.z() / step)};
  };
  out.push_back(cell(p.row(0).transpose()));
  for (Eigen::Index i = 0; i + 1 < p.rows(); ++i) {
    const Eigen::Vector3d d = p.row(i + 1) - p.row(i);
    const long n = std::lround(d.norm() / step);
    EXPECT_NEAR(d.norm(), n * step, 1e-9);
    EXPECT_EQ((d.array().abs() > 1e-9).count(), 1) << "segment " << i << " is not axis-aligned";
    for (long k = 1; k <= n; ++k) out.push_back(cell(p.row(i).transpose() + d * (static_cast<double>(k) / n)));
  }
  return out;
}

TEST(Parameterization, StraightLineFrameAndArcLength) {
  const Parameterization c = make_parameterization(pts({{0, 0, 0}, {3, 0, 0}, {7, 0, 0}}));
  EXPECT_DOUBLE_EQ(c.length(), 7.0);
  EXPECT_EQ(c.segment_count(), 2);
  Eigen::Vector3d o;
  Eigen::Matrix3d f;
  frame_at(c, c.segment_at(5.0), 5.0, o, f);
  EXPECT_TRUE(o.isApprox(Eigen::Vector3d(5, 0, 0)));
  EXPECT_TRUE(f.col(0).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(f.col(2).isApprox(Eigen::Vector3d::UnitZ()));  // up stays up
  EXPECT_TRUE(f.col(1).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_EQ(c.turn_angles[1], 0.0);
}

TEST(Parameterization, FramesAreTheMinimalRotationOfThePreviousOne) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  PointsD p(12, 3);
  Eigen::Vector3d x(0, 0, 0), dir(1, 0, 0);
  for (int i = 0; i < 12; ++i) {
    p.row(i) = x.transpose();
    dir = (dir + 0.8 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    x += (1.0 + 0.5 * (u(rng) + 1)) * dir;  // unequal segment lengths
  }
  const Parameterization c = make_parameterization(p);
  for (int s = 0; s < c.segment_count(); ++s) {
    const Eigen::Vector3d t = c.tangents.row(s), n = c.normals.row(s), b = c.binormals.row(s);
    EXPECT_NEAR(t.dot(n), 0, 1e-12);
    EXPECT_NEAR(n.norm(), 1, 1e-12);
    EXPECT_TRUE(t.cross(n).isApprox(b, 1e-12));
    if (s == 0) continue;
    // Independent expectation: rotate the previous normal about t_prev x t by the turn angle.
    const Eigen::Vector3d tp = c.tangents.row(s - 1), np = c.normals.row(s - 1);
    const Eigen::Vector3d axis = tp.cross(t);
    const Eigen::Vector3d want2 = Eigen::AngleAxisd(std::acos(std::clamp(tp.dot(t), -1.0, 1.0)), axis.normalized()) * np;
    EXPECT_TRUE(n.isApprox(want2, 1e-9)) << "segment " << s;
  }
}

TEST(Parameterization, TiltTurnsTheFrameAboutTheTangent) {
  const Parameterization c = make_parameterization(pts({{0, 0, 0}, {4, 0, 0}}), {0.0, M_PI / 2});
  Eigen::Vector3d o;
  Eigen::Matrix3d f;
  frame_at(c, 0, 4.0, o, f);
  EXPECT_TRUE(f.col(2).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));  // binormal turned by 90 degrees
  frame_at(c, 0, 2.0, o, f);
  EXPECT_NEAR(f.col(2).z(), std::cos(M_PI / 4), 1e-12);
}

TEST(Parameterization, HilbertCurveVisitsEveryCellOnceWithUnitSteps) {
  for (const bool three_d : {false, true}) {
    const int order = 2;
    const PointsD h = hilbert_curve(order, 1.5, three_d);
    const auto cells = cells_of(h, 1.5);
    const std::size_t expected = three_d ? 64 : 16;
    ASSERT_EQ(cells.size(), expected);
    std::set<std::array<long, 3>> distinct(cells.begin(), cells.end());
    EXPECT_EQ(distinct.size(), expected);
    for (const auto& c : cells)
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(c[k], 0);
        EXPECT_LT(c[k], (k == 2 && !three_d) ? 1 : 4);
      }
    const Parameterization p = make_parameterization(h);
    EXPECT_NEAR(p.length(), 1.5 * (expected - 1), 1e-9);
  }
  EXPECT_THROW(hilbert_curve(0, 1, false), Error);
  EXPECT_THROW(hilbert_curve(2, 0, false), Error);
}

TEST(Parameterization, TurtleWalkIsSelfAvoidingAndSeeded) {
  const PointsD a = turtle_walk(12, 2.0, false, 5);
  const auto cells = cells_of(a, 2.0);
  ASSERT_EQ(cells.size(), 13u);
  const std::set<std::array<long, 3>> distinct(cells.begin(), cells.end());
  EXPECT_EQ(distinct.size(), 13u);
  EXPECT_EQ(a, turtle_walk(12, 2.0, false, 5));
  bool differs = false;
  for (std::uint64_t s = 6; s < 10 && !differs; ++s) {
    // Walks keep only their corners, so two of them may differ in length (Eigen's != needs equal sizes).
    const PointsD b = turtle_walk(12, 2.0, false, s);
    differs = b.rows() != a.rows() || b != a;
  }
  EXPECT_TRUE(differs);
  EXPECT_NO_THROW(make_parameterization(a));
  EXPECT_THROW(turtle_walk(0, 1.0, false, 1), Error);
}

TEST(Parameterization, RandomWalkRespectsItsOptions) {
  RandomWalkOptions o;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const PointsD w = random_walk(o, seed);
    EXPECT_GE(w.rows(), o.min_vertices);
    EXPECT_LE(w.rows(), o.max_vertices);
    for (Eigen::Index i = 0; i + 1 < w.rows(); ++i) EXPECT_GE((w.row(i + 1) - w.row(i)).norm(), o.min_segment);
    for (Eigen::Index i = 0; i + 1 < w.rows(); ++i)
      for (Eigen::Index k = i + 2; k + 1 < w.rows(); ++k)
        EXPECT_GE(segment_distance(w.row(i).transpose(), w.row(i + 1).transpose(), w.row(k).transpose(),
                                   w.row(k + 1).transpose()), o.clearance);
    EXPECT_EQ(w, random_walk(o, seed));
  }
}

TEST(Parameterization, BadCurvesThrowWithTheReason) {
  auto message = [](const PointsD& p) {
    try {
      make_parameterization(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(pts({{0, 0, 0}})).find("at least 2 points"), std::string::npos);
  EXPECT_NE(message(pts({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}})).find("zero length"), std::string::npos);
  EXPECT_NE(message(pts({{0, 0, 0}, {2, 0, 0}, {1, 0, 0}})).find("doubles back"), std::string::npos);
  EXPECT_NE(message(pts({{0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, -1, 0}})).find("self-overlapping"), std::string::npos);
  PointsD nan = pts({{0, 0, 0}, {1, 0, 0}});
  nan(1, 1) = std::nan("");
  EXPECT_NE(message(nan).find("NaN"), std::string::npos);
  EXPECT_THROW(make_parameterization(pts({{0, 0, 0}, {1, 0, 0}}), {0.0}), Error);
}

}  // namespace
}  // namespace infermod
