// construct_cloud_patch and cloud_patch_points (recognize/cloud_patch.h): which points of a box
// face grid a patch takes (Eq. 3.1 on the cloud), counted by hand.
#include <gtest/gtest.h>

#include <algorithm>

#include "infermod/recognize/cloud_patch.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::kBoxHi;
using test::kBoxLo;

constexpr double kSpacing = 0.01;

/// The test box's top face (z high, a 20 x 12 grid) then its x-high face (a 12 x 8 grid), 1 cm
/// cells, placed by a tilted pose. Point (i, j) of the top face is at x = -0.095 + 0.01 i,
/// y = -0.055 + 0.01 j; of the side face at y = -0.055 + 0.01 i, z = -0.035 + 0.01 j.
struct TopAndSide {
  test::TestCloud cloud;
  Similarity pose = test::tilted_pose();
  std::int32_t side_first = 0;

  TopAndSide() {
    cloud.add(test::box_face_grid(kBoxLo, kBoxHi, 5, kSpacing), pose);
    side_first = cloud.add(test::box_face_grid(kBoxLo, kBoxHi, 1, kSpacing), pose);
  }
  static std::int32_t top(int i, int j) { return i * 12 + j; }
  std::int32_t side(int i, int j) const { return side_first + i * 8 + j; }

  Indices patch(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius, double alpha) {
    Indices p = cloud_patch_points(cloud.view(), pose.apply(center), pose.apply_normal(normal), radius, alpha);
    std::sort(p.begin(), p.end());
    return p;
  }
};

Indices sorted(Indices a) {
  std::sort(a.begin(), a.end());
  return a;
}

TEST(CloudPatch, TakesTheGridPointsWithinTheRadius) {
  TopAndSide s;
  ASSERT_EQ(s.side_first, 240);
  // At top point (10, 6): its 4 neighbors are 1 cm away, the 4 diagonal ones 1.41 cm.
  const Eigen::Vector3d at(0.005, 0.005, kBoxHi.z());
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Indices cross = sorted({s.top(10, 6), s.top(9, 6), s.top(11, 6), s.top(10, 5), s.top(10, 7)});
  EXPECT_EQ(s.patch(at, up, 0.0105, 95.0), cross);
  const Indices square = sorted({s.top(10, 6), s.top(9, 6), s.top(11, 6), s.top(10, 5), s.top(10, 7), s.top(9, 5),
                                 s.top(9, 7), s.top(11, 5), s.top(11, 7)});
  EXPECT_EQ(s.patch(at, up, 0.0145, 95.0), square);
}

TEST(CloudPatch, AtAnEdgeTheSupportAngleDecidesWhichFacesCount) {
  TopAndSide s;
  // On the edge between the two faces, by top point (19, 6) and side point (6, 7): three points
  // of each face lie within 1.2 cm (0.5 cm and 1.12 cm away), the next ones 1.5 cm.
  const Eigen::Vector3d at(kBoxHi.x(), 0.005, kBoxHi.z());
  const Indices top = sorted({s.top(19, 5), s.top(19, 6), s.top(19, 7)});
  const Indices side = sorted({s.side(5, 7), s.side(6, 7), s.side(7, 7)});
  Indices both = top;
  both.insert(both.end(), side.begin(), side.end());
  // Looking along the top's normal: the side's normals are 90 degrees off.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_EQ(s.patch(at, up, 0.012, 95.0), sorted(both));
  EXPECT_EQ(s.patch(at, up, 0.012, 30.0), top);
  // Along the edge's bisector both faces are 45 degrees off.
  const Eigen::Vector3d bisector = Eigen::Vector3d(1, 0, 1).normalized();
  EXPECT_EQ(s.patch(at, bisector, 0.012, 50.0), sorted(both));
  EXPECT_TRUE(s.patch(at, bisector, 0.012, 40.0).empty());
}

TEST(CloudPatch, InactivePointsAreLeftOut) {
  TopAndSide s;
  s.cloud.deactivate(s.top(19, 6));
  s.cloud.deactivate(s.side(5, 7));
  const Eigen::Vector3d at(kBoxHi.x(), 0.005, kBoxHi.z());
  EXPECT_EQ(s.patch(at, Eigen::Vector3d::UnitZ(), 0.012, 95.0),
            sorted({s.top(19, 5), s.top(19, 7), s.side(6, 7), s.side(7, 7)}));
}

TEST(CloudPatch, SignatureOnlyFromMinPointsOn) {
  TopAndSide s;
  const CloudView view = s.cloud.view();
  const Eigen::Vector3d at = s.pose.apply(Eigen::Vector3d(kBoxHi.x(), 0.005, kBoxHi.z()));
  const Eigen::Vector3d up = s.pose.apply_normal(Eigen::Vector3d::UnitZ());
  const int omega = test::box_model().priors.options.omega;
  const CloudPatch short_of = construct_cloud_patch(view, at, up, 0.012, 95.0, omega, 7);
  EXPECT_EQ(short_of.points.size(), 6u);
  EXPECT_FALSE(short_of.has_signature());
  const CloudPatch enough = construct_cloud_patch(view, at, up, 0.012, 95.0, omega, 6);
  EXPECT_EQ(sorted(enough.points), sorted(cloud_patch_points(view, at, up, 0.012, 95.0)));
  ASSERT_TRUE(enough.has_signature());
  // The same descriptor layout as the template's priors, so the two can be compared.
  EXPECT_EQ(enough.signature.size(), test::box_model().descriptors.cols());
  EXPECT_TRUE(enough.signature.allFinite());
  // The frame sits at the points' center of mass: on the edge, 2.5 mm in from each face.
  const Eigen::Vector3d center = s.pose.apply(Eigen::Vector3d(kBoxHi.x() - 0.0025, 0.005, kBoxHi.z() - 0.0025));
  EXPECT_LT((enough.frame.center - center).norm(), 1e-6);
}

}  // namespace
}  // namespace infermod
