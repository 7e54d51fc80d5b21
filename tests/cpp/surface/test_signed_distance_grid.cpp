#include <gtest/gtest.h>

#include "infermod/surface/signed_distance_grid.h"
#include "surface/surface_test_helpers.h"
#include "test_helpers.h"

namespace infermod {
namespace {

TEST(SurfaceGrid, SphereDistanceIsSignedAndAccurateInTheBand) {
  const PointCloud s = test::sphere_cloud(20000, 1.0f);
  SignedDistanceOptions o;
  o.voxel_size = 0.025f;
  const SignedDistanceGrid g = signed_distance_grid(s.positions, s.normals, o);
  EXPECT_FLOAT_EQ(g.voxel_size(), 0.025f);
  EXPECT_FLOAT_EQ(g.band(), 2.0f * 0.025f);
  const Eigen::Vector3f dirs[3] = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0.3f, -0.5f, 0.8f).normalized(),
                                   Eigen::Vector3f(-0.6f, 0.6f, -0.53f).normalized()};
  for (const auto& d : dirs)
    for (const float r : {0.975f, 0.99f, 1.0f, 1.01f, 1.025f}) EXPECT_NEAR(g.value(r * d), r - 1.0f, 2e-3f) << "radius " << r;
  // Far inside and far outside the band: clamped, with the right sign.
  EXPECT_FLOAT_EQ(g.value(Eigen::Vector3f::Zero()), -g.band());
  EXPECT_FLOAT_EQ(g.value(Eigen::Vector3f(2, 0, 0)), g.band());
  // The band hugs the surface: about 3 layers of voxels over the sphere's area.
  const double layer = 4 * M_PI / (0.025 * 0.025);
  EXPECT_GT(g.active_voxel_count(), 2 * layer);
  EXPECT_LT(g.active_voxel_count(), 5 * layer);
  const AxisAlignedBox b = g.active_bounds();
  EXPECT_NEAR(b.max.x(), 1.025f, 0.013f);
}

TEST(SurfaceGrid, VoxelSizeDefaultsFromSampleSpacing) {
  const PointCloud s = test::sphere_cloud(5000, 2.0f);
  const SignedDistanceGrid g = signed_distance_grid(s.positions, s.normals);
  const float spacing = std::sqrt(4.0f * static_cast<float>(M_PI) * 4.0f / 5000.0f);
  EXPECT_NEAR(g.voxel_size(), SignedDistanceOptions{}.voxel_factor * spacing, 0.2f * spacing);
}

TEST(SurfaceGrid, BadOptionsAreRejected) {
  const PointCloud s = test::sphere_cloud(100);
  SignedDistanceOptions o;
  o.band_width = 0;
  EXPECT_NE(test::error_message([&] { signed_distance_grid(s.positions, s.normals, o); }).find("band_width must be in [1, 16]"),
            std::string::npos);
  o = {};
  o.voxel_size = 1e-9f;
  EXPECT_NE(test::error_message([&] { signed_distance_grid(s.positions, s.normals, o); }).find("too small"), std::string::npos);
}

}  // namespace
}  // namespace infermod
