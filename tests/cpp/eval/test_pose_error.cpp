#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "infermod/base/error.h"
#include "infermod/eval/pose_error.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * kPi / 180, axis.normalized()).toRotationMatrix();
}

// A ring of radius rho about the z axis through c: every point of it moves by exactly
// 2 rho sin(theta / 2) when the ring turns by theta about that axis.
PointsD ring(double rho, const Eigen::Vector3d& c, int n = 64) {
  PointsD p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) = (c + rho * Eigen::Vector3d(std::cos(2 * kPi * i / n), std::sin(2 * kPi * i / n), 0)).transpose();
  return p;
}

Symmetries about(const Eigen::Vector3d& c) {
  Symmetries s;
  s.discrete = {Eigen::Matrix3d::Identity()};
  s.center = c;
  return s;
}

const Eigen::Vector3d kC(1, -2, 0.5);
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

// The pose turning template coordinates by deg about the z axis through kC, then moving by t.
Pose turned(double deg, const Eigen::Vector3d& t = Eigen::Vector3d::Zero()) {
  const Eigen::Matrix3d r = rot(deg, kZ);
  return compose_pose(1.0, r, kC - r * kC + t);
}

TEST(PoseError, AddOfATurnWithoutSymmetry) {
  const PointsD p = ring(0.7, kC);
  EXPECT_NEAR(symmetric_add(p, turned(50), Pose::Identity(), about(kC)), 2 * 0.7 * std::sin(25 * kPi / 180), 1e-12);
  EXPECT_NEAR(mssd(p, turned(50), Pose::Identity(), about(kC)), 2 * 0.7 * std::sin(25 * kPi / 180), 1e-12);
  // A pure shift: every point moves by its length.
  EXPECT_NEAR(symmetric_add(p, turned(0, {0.3, 0.4, 0}), Pose::Identity(), about(kC)), 0.5, 1e-12);
}

TEST(PoseError, MspdOfAShiftAcrossTheViewByHand) {
  // A ring facing the camera at depth 2: a sideways shift of 0.01 moves every vertex's image
  // by fx x 0.01 / 2 pixels.
  const Eigen::Vector3d c(0.1, -0.05, 2.0);
  const PointsD p = ring(0.3, c);
  const PinholeCamera cam{600, 580, 320, 240, 640};
  const Pose shift = compose_pose(1.0, Eigen::Matrix3d::Identity(), {0.01, 0, 0});
  EXPECT_NEAR(mspd(p, shift, Pose::Identity(), about(c), cam), 600 * 0.01 / 2.0, 1e-9);
  // A shift along the view moves the image of the vertex farthest from the optical axis most.
  const Pose back = compose_pose(1.0, Eigen::Matrix3d::Identity(), {0, 0, 0.5});
  double worst = 0;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    const double x = p(i, 0), y = p(i, 1), z = p(i, 2);
    worst = std::max(worst, std::hypot(600 * x / (z + 0.5) - 600 * x / z, 580 * y / (z + 0.5) - 580 * y / z));
  }
  EXPECT_NEAR(mspd(p, back, Pose::Identity(), about(c), cam), worst, 1e-9);
  // A ring turned about the view axis through its center, with that turn as a symmetry: 0.
  Symmetries s = about(c);
  s.continuous = true;
  s.axis = kZ;
  const Eigen::Matrix3d r = rot(40, kZ);
  EXPECT_LT(mspd(p, compose_pose(1.0, r, c - r * c), Pose::Identity(), s, cam), 1e-6);
  // Behind the camera, or without focal lengths: an error naming the problem.
  EXPECT_THROW(mspd(p, compose_pose(1.0, Eigen::Matrix3d::Identity(), {0, 0, -5}), Pose::Identity(), about(c), cam), Error);
  EXPECT_THROW(mspd(p, shift, Pose::Identity(), about(c), PinholeCamera{}), Error);
}

TEST(PoseError, DiscreteSymmetryForgivesItsTurnsOnly) {
  Symmetries s = about(kC);
  for (int k = 1; k < 4; ++k) s.discrete.push_back(rot(90 * k, kZ));  // a square's turns
  const PointsD p = ring(0.7, kC);
  EXPECT_NEAR(symmetric_add(p, turned(270), Pose::Identity(), s), 0.0, 1e-12);
  // 100 degrees is 10 away from the nearest element.
  EXPECT_NEAR(symmetric_add(p, turned(100), Pose::Identity(), s), 2 * 0.7 * std::sin(5 * kPi / 180), 1e-12);
}

TEST(PoseError, ContinuousAxisForgivesAnyTurnAboutIt) {
  Symmetries s = about(kC);
  s.continuous = true;
  s.axis = kZ;
  const PointsD p = ring(0.7, kC);
  for (double deg : {0.37, 33.3, 179.9, 271.0})  // between the 1-degree samples too
    EXPECT_LT(symmetric_add(p, turned(deg), Pose::Identity(), s), 1e-7) << deg;
  // A turn about another axis still counts: 90 degrees about x lifts the ring out of its plane.
  const Pose tilt = compose_pose(1.0, rot(90, Eigen::Vector3d::UnitX()), kC - rot(90, Eigen::Vector3d::UnitX()) * kC);
  EXPECT_GT(mssd(p, tilt, Pose::Identity(), s), 0.5);
}

TEST(PoseError, SphericalKeepsOnlyTheCenterDistance) {
  Symmetries s = about(kC);
  s.spherical = true;
  const PointsD p = ring(0.7, kC);
  const Pose f = compose_pose(1.0, rot(77, {1, 2, 3}), Eigen::Vector3d(0.1, 0.2, -0.2) + kC - rot(77, {1, 2, 3}) * kC);
  EXPECT_NEAR(symmetric_add(p, f, Pose::Identity(), s), 0.3, 1e-9);
  EXPECT_NEAR(mssd(p, f, Pose::Identity(), s), 0.3, 1e-9);
}

TEST(PoseError, NoPointsIsAnError) {
  EXPECT_THROW(symmetric_add(PointsD(0, 3), Pose::Identity(), Pose::Identity(), about(kC)), Error);
}

}  // namespace
}  // namespace infermod
