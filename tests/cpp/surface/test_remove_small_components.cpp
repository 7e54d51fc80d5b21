#include <gtest/gtest.h>

#include "infermod/surface/remove_small_components.h"
#include "surface/surface_test_helpers.h"

namespace infermod {
namespace {

// A regular octahedron of "radius" r (volume 4/3 r^3), outward or inward, appended to m.
void add_octahedron(Mesh& m, Eigen::Vector3f c, float r, bool outward) {
  const auto base = static_cast<std::int32_t>(m.vertices.rows());
  m.vertices.conservativeResize(base + 6, 3);
  m.vertices.row(base + 0) = (c + Eigen::Vector3f(r, 0, 0)).transpose();
  m.vertices.row(base + 1) = (c + Eigen::Vector3f(-r, 0, 0)).transpose();
  m.vertices.row(base + 2) = (c + Eigen::Vector3f(0, r, 0)).transpose();
  m.vertices.row(base + 3) = (c + Eigen::Vector3f(0, -r, 0)).transpose();
  m.vertices.row(base + 4) = (c + Eigen::Vector3f(0, 0, r)).transpose();
  m.vertices.row(base + 5) = (c + Eigen::Vector3f(0, 0, -r)).transpose();
  const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const auto fb = m.faces.rows();
  m.faces.conservativeResize(fb + 8, 3);
  for (int i = 0; i < 8; ++i)
    m.faces.row(fb + i) << base + f[i][0], base + (outward ? f[i][1] : f[i][2]), base + (outward ? f[i][2] : f[i][1]);
}

TEST(SurfaceComponents, OctahedronVolumeIsExact) {
  Mesh m;
  add_octahedron(m, Eigen::Vector3f(5, -3, 2), 2.0f, true);
  EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * 8.0, 1e-5);
  Mesh inv;
  add_octahedron(inv, Eigen::Vector3f(5, -3, 2), 2.0f, false);
  EXPECT_NEAR(signed_volume(inv), -4.0 / 3.0 * 8.0, 1e-5);
}

TEST(SurfaceComponents, DropsSmallBubbleAndFragmentKeepsTheBody) {
  Mesh m;
  add_octahedron(m, Eigen::Vector3f(0.05f, 0, 0), 0.1f, false);  // interior bubble, inward (faces first)
  add_octahedron(m, Eigen::Vector3f(0, 0, 0), 1.0f, true);       // the body
  add_octahedron(m, Eigen::Vector3f(3, 0, 0), 0.2f, true);       // loose fragment, 0.8% of the body
  add_octahedron(m, Eigen::Vector3f(-3, 0, 0), 0.5f, true);      // 12.5%: kept
  const ComponentRemovalResult r = remove_small_components(m, 0.01);
  EXPECT_EQ(r.components, 4u);
  EXPECT_EQ(r.removed, 2u);
  ASSERT_EQ(m.faces.rows(), 16);
  ASSERT_EQ(m.vertices.rows(), 12);
  EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * (1.0 + 0.125), 1e-5);
  // Kept vertices keep their order: the body's +x vertex comes first.
  EXPECT_FLOAT_EQ(m.vertices(0, 0), 1.0f);
  EXPECT_TRUE(test::topology(m).closed_manifold());
}

TEST(SurfaceComponents, ZeroFractionKeepsEverything) {
  Mesh m;
  add_octahedron(m, Eigen::Vector3f(0, 0, 0), 1.0f, true);
  add_octahedron(m, Eigen::Vector3f(3, 0, 0), 0.01f, true);
  const ComponentRemovalResult r = remove_small_components(m, 0.0);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.removed, 0u);
  EXPECT_EQ(m.faces.rows(), 16);
  EXPECT_THROW(remove_small_components(m, 1.5), Error);
}

}  // namespace
}  // namespace infermod
