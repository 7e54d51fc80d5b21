#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/priors/symmetry_detection.h"
#include "priors/template_meshes.h"
#include "scan/shapes.h"
#include "test_helpers.h"

namespace infermod {
namespace {

Symmetries detect(const Mesh& m) { return detect_symmetries(m.vertices, m.faces); }

// Every element is a rotation, the identity comes first, and no two are the same.
void expect_rotation_set(const Symmetries& s) {
  ASSERT_FALSE(s.discrete.empty());
  EXPECT_TRUE(s.discrete[0].isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  for (std::size_t i = 0; i < s.discrete.size(); ++i) {
    EXPECT_NEAR(s.discrete[i].determinant(), 1.0, 1e-9);  // a rotation, never a reflection
    EXPECT_TRUE((s.discrete[i] * s.discrete[i].transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
    for (std::size_t j = 0; j < i; ++j) EXPECT_GT((s.discrete[i] - s.discrete[j]).norm(), 0.01) << i << " " << j;
  }
}

TEST(SymmetryDetection, BoxWithThreeDifferentSidesHasTheThreeHalfTurns) {
  const Symmetries s = detect(test::box_mesh(Eigen::Vector3f(-0.5f, -0.3f, -0.15f), Eigen::Vector3f(0.5f, 0.3f, 0.15f)));
  expect_rotation_set(s);
  EXPECT_FALSE(s.continuous);
  EXPECT_FALSE(s.spherical);
  ASSERT_EQ(s.discrete.size(), 4u);
  // Each non-identity element is a half turn about a coordinate axis: a diagonal of +-1 with two -1.
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_NEAR(s.discrete[i].trace(), -1.0, 1e-6);
    EXPECT_NEAR(s.discrete[i].cwiseAbs().diagonal().sum(), 3.0, 1e-6);
  }
  EXPECT_LT(s.center.norm(), 1e-6);
}

TEST(SymmetryDetection, CubeHasTwentyFourRotations) {
  const auto cube = test::cube_mesh(2);
  const Symmetries s = detect_symmetries(cube.vertices, cube.faces);
  expect_rotation_set(s);
  EXPECT_EQ(s.discrete.size(), 24u);
  EXPECT_FALSE(s.continuous);
  EXPECT_TRUE(s.center.isApprox(Eigen::Vector3d(0.5, 0.5, 0.5), 1e-6));
  // The group is closed: every product is in it.
  for (const auto& a : s.discrete)
    for (const auto& b : s.discrete) {
      bool in = false;
      for (const auto& c : s.discrete) in = in || (a * b - c).norm() < 1e-6;
      EXPECT_TRUE(in);
    }
}

TEST(SymmetryDetection, CylinderIsContinuousWithAFlip) {
  const Symmetries s = detect(test::cylinder_mesh(0.3f, 0.6f));
  expect_rotation_set(s);
  EXPECT_TRUE(s.continuous);
  EXPECT_FALSE(s.spherical);
  EXPECT_NEAR(std::abs(s.axis.z()), 1.0, 1e-6);
  ASSERT_EQ(s.discrete.size(), 2u);  // the identity and a half turn about an axis across the cylinder
  EXPECT_NEAR(s.discrete[1].trace(), -1.0, 1e-3);
  EXPECT_NEAR(s.discrete[1](2, 2), -1.0, 1e-3);
  EXPECT_TRUE(s.center.isApprox(Eigen::Vector3d(0, 0, 0.3), 1e-5));
  // symmetry_rotations samples the set: 2 x 8 rotations for 8 steps.
  EXPECT_EQ(symmetry_rotations(s, 8).size(), 16u);
}

TEST(SymmetryDetection, ConeIsContinuousWithoutAFlip) {
  // A cylinder whose top ring shrinks to a point: turning it upside down is no symmetry.
  Mesh cone = test::cylinder_mesh(0.3f, 0.6f);
  for (Eigen::Index i = 0; i < cone.vertices.rows(); ++i)
    if (cone.vertices(i, 2) > 0.5f) cone.vertices(i, 0) *= 0.05f, cone.vertices(i, 1) *= 0.05f;
  const Symmetries s = detect(cone);
  EXPECT_TRUE(s.continuous);
  EXPECT_EQ(s.discrete.size(), 1u);
}

TEST(SymmetryDetection, SphereIsSpherical) {
  // Every rotation maps a ball onto itself; the set says so rather than listing an axis.
  const auto ball = test::sphere_mesh(24, 48);
  const Symmetries s = detect_symmetries(ball.vertices, ball.faces);
  EXPECT_TRUE(s.spherical);
  EXPECT_EQ(s.discrete.size(), 1u);
  EXPECT_FALSE(s.none());
}

TEST(SymmetryDetection, BumpedBoxHasOnlyTheIdentity) {
  const Symmetries s = detect(test::bumped_box_mesh());
  EXPECT_TRUE(s.none());
  EXPECT_EQ(s.discrete.size(), 1u);
  // Its base alone would have passed the half turns: the tests show they were tried and failed.
  int half_turns = 0;
  for (const auto& t : s.tests) half_turns += std::abs(t.angle_deg - 180) < 1e-9 && !t.passed;
  EXPECT_GT(half_turns, 0);
}

TEST(SymmetryDetection, BadInputIsAnError) {
  EXPECT_THROW(detect_symmetries(Points(0, 3), Faces(0, 3)), Error);
  SymmetryOptions o;
  o.samples = 5;
  const Mesh box = test::box_mesh();
  try {
    detect_symmetries(box.vertices, box.faces, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos);
  }
}

// The real YCB meshes (scans: not exactly symmetric). docs/symmetry.md records what each gives.
Symmetries ycb(const std::string& file) {
  const Mesh m = read_mesh(file);
  return detect_symmetries(m.vertices, m.faces);
}

TEST(SymmetryDetection, YcbCansAreContinuous) {
  for (const char* name : {"YcbTomatoSoupCan.obj", "YcbMasterChefCan.obj"}) {
    INFERMOD_REQUIRE_SHARED(path, std::string("ycb/") + name);
    const Symmetries s = ycb(path);
    EXPECT_TRUE(s.continuous) << name;
    EXPECT_FALSE(s.spherical) << name;
  }
}

TEST(SymmetryDetection, YcbBoxesHaveFourRotations) {
  for (const char* name : {"YcbCrackerBox.obj", "YcbGelatinBox.obj"}) {
    INFERMOD_REQUIRE_SHARED(path, std::string("ycb/") + name);
    const Symmetries s = ycb(path);
    EXPECT_FALSE(s.continuous) << name;
    EXPECT_EQ(s.discrete.size(), 4u) << name;
  }
}

TEST(SymmetryDetection, YcbDrillAndBananaHaveOnlyTheIdentity) {
  for (const char* name : {"YcbPowerDrill.obj", "YcbBanana.obj"}) {
    INFERMOD_REQUIRE_SHARED(path, std::string("ycb/") + name);
    EXPECT_TRUE(ycb(path).none()) << name;
  }
}

}  // namespace
}  // namespace infermod
