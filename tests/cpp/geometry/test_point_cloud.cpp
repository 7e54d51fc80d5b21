#include <cmath>

#include "infermod/base/error.h"
#include "infermod/geometry/bounds.h"
#include "infermod/geometry/point_cloud.h"
#include "test_helpers.h"

using namespace infermod;

TEST(PointCloud, SelectKeepsNormalsAndColorsOfChosenRows) {
  PointCloud c;
  c.positions.resize(3, 3);
  c.positions << 0, 0, 0, 1, 2, 3, 4, 5, 6;
  c.normals = Points::Zero(3, 3);
  c.normals.col(2).setOnes();
  c.colors = Points::Constant(3, 3, 0.5f);
  const PointCloud s = select_points(c, {2, 0});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.positions(0, 1), 5.0f);
  EXPECT_EQ(s.positions(1, 0), 0.0f);
  EXPECT_EQ(s.normals(0, 2), 1.0f);
  EXPECT_EQ(s.colors(1, 0), 0.5f);
  EXPECT_THROW(select_points(c, {3}), Error);
}

TEST(PointCloud, ValidationNamesTheBadPoint) {
  PointCloud c;
  c.positions = Points::Zero(4, 3);
  c.positions(2, 1) = std::nanf("");
  try {
    validate_point_cloud(c, "scan.ply");
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scan.ply: point 2"), std::string::npos) << e.what();
  }
}

TEST(Bounds, BoxOfKnownPoints) {
  Points p(2, 3);
  p << -1, 2, 0, 3, -2, 1;
  const auto b = bounding_box(p);
  EXPECT_EQ(b.min, Eigen::Vector3f(-1, -2, 0));
  EXPECT_EQ(b.max, Eigen::Vector3f(3, 2, 1));
  EXPECT_FLOAT_EQ(b.diagonal(), std::sqrt(16.0f + 16.0f + 1.0f));
  EXPECT_THROW(bounding_box(Points()), Error);
}
