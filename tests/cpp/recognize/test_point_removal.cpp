// points_to_remove: which active points a kept object takes out of the cloud, in the fast
// (bounding box) and the accurate (surface) mode.
#include <gtest/gtest.h>

#include <algorithm>

#include "infermod/base/error.h"
#include "infermod/recognize/point_removal.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;
using test::kBoxHi;
using test::kBoxLo;

/// A posed box's cloud with points of known kinds (indices per kind).
struct RemovalScene {
  test::TestCloud cloud;
  Similarity pose = test::tilted_pose();
  Indices surface, inside, just_outside, outside, far, removed;
};

Indices range(std::int32_t first, std::int32_t count) {
  Indices r(static_cast<std::size_t>(count));
  for (std::int32_t k = 0; k < count; ++k) r[static_cast<std::size_t>(k)] = first + k;
  return r;
}

RemovalScene removal_scene() {
  RemovalScene s;
  // On every face (a tenth of a millimeter under it, so the box test does not hinge on
  // rounding), away from the edges.
  for (int f = 0; f < 6; ++f) {
    const test::OrientedPoints g = test::box_face_grid(kBoxLo, kBoxHi, f, 0.02, 0.01, 1e-4);
    const Indices r = range(s.cloud.add(g, s.pose), static_cast<std::int32_t>(g.size()));
    s.surface.insert(s.surface.end(), r.begin(), r.end());
  }
  // Inside the solid, 2 cm or more from every face.
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p(c & 1 ? 0.05 : -0.05, c & 2 ? 0.03 : -0.03, c & 4 ? 0.02 : -0.02);
    s.inside.push_back(s.cloud.add_point(p, Eigen::Vector3d::UnitZ(), s.pose));
  }
  s.inside.push_back(s.cloud.add_point(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), s.pose));
  // Over each face's center, 1 mm and 15 mm out.
  const Eigen::Vector3d center = 0.5 * (kBoxLo + kBoxHi);
  for (int f = 0; f < 6; ++f) {
    const Eigen::Vector3d n = test::box_face_normal(f);
    Eigen::Vector3d on = center;
    on[f / 2] = f % 2 ? kBoxHi[f / 2] : kBoxLo[f / 2];
    s.just_outside.push_back(s.cloud.add_point(on + 0.001 * n, n, s.pose));
    s.outside.push_back(s.cloud.add_point(on + 0.015 * n, n, s.pose));
  }
  s.far.push_back(s.cloud.add_point({1.0, 0.0, 0.0}, Eigen::Vector3d::UnitX(), s.pose));
  s.far.push_back(s.cloud.add_point({0.0, -0.5, 0.3}, Eigen::Vector3d::UnitY(), s.pose));
  // Points already taken by another object are never handed out again.
  for (std::size_t k = 0; k < s.surface.size(); k += 7) {
    s.cloud.deactivate(s.surface[k]);
    s.removed.push_back(s.surface[k]);
  }
  s.removed.push_back(s.inside.front());
  s.cloud.deactivate(s.inside.front());
  return s;
}

/// The union of the given kinds, without the inactive points, sorted.
Indices expected(const RemovalScene& s, std::initializer_list<const Indices*> kinds) {
  Indices out;
  for (const Indices* k : kinds)
    for (const std::int32_t i : *k)
      if (std::find(s.removed.begin(), s.removed.end(), i) == s.removed.end()) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

Indices removed_by(RemovalScene& s, RemovalMode mode, double margin, double distance = 0.0) {
  RemovalOptions o;
  o.mode = mode;
  o.margin = margin;
  o.distance = distance;
  Indices r = points_to_remove(s.cloud.view(), box_model(), s.pose, o);
  std::sort(r.begin(), r.end());
  return r;
}

TEST(PointRemoval, BoundingBoxModeTakesEverythingInTheGrownBox) {
  RemovalScene s = removal_scene();
  EXPECT_EQ(removed_by(s, RemovalMode::BoundingBox, 0.0), expected(s, {&s.surface, &s.inside}));
  EXPECT_EQ(removed_by(s, RemovalMode::BoundingBox, 0.003), expected(s, {&s.surface, &s.inside, &s.just_outside}));
  EXPECT_EQ(removed_by(s, RemovalMode::BoundingBox, 0.02),
            expected(s, {&s.surface, &s.inside, &s.just_outside, &s.outside}));
}

TEST(PointRemoval, SurfaceModeSparesPointsAwayFromTheSurfaceOutsideTheSolid) {
  RemovalScene s = removal_scene();
  // The 15 mm points are in the grown box but farther than the distance from the surface:
  // another object's. The 1 mm points are within it, but only count once the box reaches them.
  EXPECT_EQ(removed_by(s, RemovalMode::Surface, 0.02, 0.005), expected(s, {&s.surface, &s.inside, &s.just_outside}));
  EXPECT_EQ(removed_by(s, RemovalMode::Surface, 0.0, 0.005), expected(s, {&s.surface, &s.inside}));
  EXPECT_EQ(removed_by(s, RemovalMode::Surface, 0.02, 0.02),
            expected(s, {&s.surface, &s.inside, &s.just_outside, &s.outside}));
}

TEST(PointRemoval, RejectsANegativeMarginAndASurfaceModeWithoutDistance) {
  RemovalScene s = removal_scene();
  EXPECT_THROW(removed_by(s, RemovalMode::BoundingBox, -0.001), Error);
  EXPECT_THROW(removed_by(s, RemovalMode::Surface, 0.01, 0.0), Error);
}

}  // namespace
}  // namespace infermod
