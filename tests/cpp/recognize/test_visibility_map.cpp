// The scanner's-eye depth map against a plane seen from above: points on it, above it (the
// scanner looked through them) and below it (hidden), and directions it holds nothing for.
#include <gtest/gtest.h>

#include <cmath>

#include "infermod/base/error.h"
#include "infermod/recognize/visibility_map.h"

using namespace infermod;

namespace {

/// A 1 m square of the plane z = 0 sampled every centimeter: 10,000 points per square meter.
Points floor_grid() {
  Points p(101 * 101, 3);
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) p.row(i * 101 + j) << -0.5f + 0.01f * i, -0.5f + 0.01f * j, 0.0f;
  return p;
}

}  // namespace

TEST(VisibilityMap, PlaneSeenFromAbove) {
  const VisibilityMap map(floor_grid(), Eigen::Vector3f(0.1f, 0.0f, 1.0f), 10000.0);
  ASSERT_FALSE(map.empty());
  EXPECT_EQ(map.classify({0.2, 0.15, 0.0}, 0.005), Visibility::Surface);
  EXPECT_EQ(map.classify({0.2, 0.15, 0.003}, 0.005), Visibility::Surface);  // within the tolerance
  EXPECT_EQ(map.classify({0.2, 0.15, 0.1}, 0.005), Visibility::Behind);     // free space above the floor
  EXPECT_EQ(map.classify({-0.3, 0.2, -0.1}, 0.005), Visibility::Hidden);    // under the floor
  EXPECT_EQ(map.classify({3.0, 0.0, 0.0}, 0.005), Visibility::Unknown);     // past the floor's edge
  EXPECT_EQ(map.classify({0.1, 0.0, 2.0}, 0.005), Visibility::Unknown);     // behind the scanner
  // A surface point: facing the scanner it is as above; facing away, or seen edge-on, hidden.
  EXPECT_EQ(map.classify_surface({0.2, 0.15, 0.1}, {0, 0, 1}, 0.005), Visibility::Behind);
  EXPECT_EQ(map.classify_surface({0.2, 0.15, 0.1}, {0, 0, -1}, 0.005), Visibility::Hidden);
  EXPECT_EQ(map.classify_surface({0.2, 0.15, 0.1}, {1, 0, 0}, 0.005), Visibility::Hidden);
}

TEST(VisibilityMap, AHoleWithNoReturnWasLookedThrough) {
  // The floor with a 20 cm square cut out of it: the scanner's rays there hit nothing.
  const Points all = floor_grid();
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < all.rows(); ++i)
    if (std::abs(all(i, 0) - 0.2f) > 0.1f || std::abs(all(i, 1)) > 0.1f) kept.push_back(i);
  Points holed(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t k = 0; k < kept.size(); ++k) holed.row(static_cast<Eigen::Index>(k)) = all.row(kept[k]);
  const VisibilityMap map(holed, Eigen::Vector3f(0.1f, 0.0f, 1.0f), 10000.0);
  EXPECT_EQ(map.classify({0.2, 0.0, 0.1}, 0.005), Visibility::Behind);   // above the hole's middle
  EXPECT_EQ(map.classify({0.2, 0.0, -0.1}, 0.005), Visibility::Behind);  // nothing in front of it either
  EXPECT_EQ(map.classify({0.2, 0.15, 0.1}, 0.005), Visibility::Behind);  // beside the hole: the floor behind
  EXPECT_EQ(map.classify({3.0, 0.0, 0.0}, 0.005), Visibility::Unknown);  // off the map
  // Just inside the hole's edge the cells around it hold floor points: not looked through.
  for (const double x : {0.105, 0.11, 0.115}) EXPECT_NE(map.classify({x, 0.0, 0.0}, 0.005), Visibility::Behind) << x;
  VisibilityMapOptions unknown;
  unknown.empty_gap_cells = -1;
  const VisibilityMap strict(holed, Eigen::Vector3f(0.1f, 0.0f, 1.0f), 10000.0, unknown);
  EXPECT_EQ(strict.classify({0.2, 0.0, 0.1}, 0.005), Visibility::Unknown);
  unknown.empty_gap_cells = -2;
  EXPECT_THROW(VisibilityMap(holed, Eigen::Vector3f(0, 0, 1), 1.0, unknown), Error);
}

TEST(VisibilityMap, BadInputGivesClearErrors) {
  const Points p = floor_grid();
  EXPECT_THROW(VisibilityMap(Points(0, 3), Eigen::Vector3f(0, 0, 1), 1.0), Error);
  EXPECT_THROW(VisibilityMap(p, Eigen::Vector3f(0, std::nanf(""), 1), 1.0), Error);
  EXPECT_THROW(VisibilityMap(p, Eigen::Vector3f(0, 0, 1), 0.0), Error);
  VisibilityMapOptions o;
  o.max_off_axis_degrees = 90.0;
  EXPECT_THROW(VisibilityMap(p, Eigen::Vector3f(0, 0, 1), 1.0, o), Error);
}
