// The verify and remove stages' checks (reconstruct/candidate_checks.h) on hand-made
// verifications and on scenes whose answers follow from the box's geometry.
#include <gtest/gtest.h>

#include <algorithm>

#include "infermod/reconstruct/candidate_checks.h"
#include "reconstruct/reconstruct_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;
using test::HandScene;
using test::kBoxHi;
using test::kBoxLo;

/// A cloud is never empty; these tests only need its one point out of the way.
void add_far_point(HandScene& s) { s.cloud.add_point(Eigen::Vector3d(5, 5, 5), Eigen::Vector3d::UnitZ()); }

/// A verification that passes every default test by a wide margin; each test changes one count.
Verification good_verification() {
  Verification v;
  v.explained = 100;
  v.in_box = 100;
  v.explained_in_box = 100;
  v.violations = 0;
  v.coverage = 0.5;
  return v;
}

TEST(CandidateChecks, CoverageMustReachMinCoverageScaledByTheFraction) {
  const VerifyStageOptions o;
  Verification v = good_verification();
  v.coverage = o.min_coverage * 1.01;
  EXPECT_TRUE(covers(v, o, 1.0));
  EXPECT_TRUE(passes(v, o));
  v.coverage = o.min_coverage * 0.99;
  EXPECT_FALSE(covers(v, o, 1.0));
  EXPECT_FALSE(passes(v, o));
  // The looser check before the walk scales the limit.
  EXPECT_TRUE(covers(v, o, 0.98));
  v.coverage = 0.5 * o.min_coverage * 0.99;
  EXPECT_FALSE(covers(v, o, 0.5));
}

TEST(CandidateChecks, ASingleViewCoversByWhatItsScannerCouldSee) {
  const VerifyStageOptions o;
  Verification v = good_verification();
  v.coverage = 0.0;
  v.visibility_tested = 1000;
  // Visible: 100 samples, at least min_visible_share of those tested.
  v.visible = 100;
  v.visible_covered = static_cast<std::int32_t>(std::ceil(o.min_visible_coverage * 100 * 1.02));
  EXPECT_TRUE(covers(v, o, 1.0));
  EXPECT_TRUE(passes(v, o));
  v.visible_covered = static_cast<std::int32_t>(std::floor(o.min_visible_coverage * 100 * 0.98));
  EXPECT_FALSE(covers(v, o, 1.0));
  // Too little of the template was visible to judge by: all of it covered does not count.
  v.visible = static_cast<std::int32_t>(std::floor(o.min_visible_share * 1000 * 0.9));
  v.visible_covered = v.visible;
  EXPECT_FALSE(covers(v, o, 1.0));
  v.visible = static_cast<std::int32_t>(std::ceil(o.min_visible_share * 1000 * 1.1));
  v.visible_covered = v.visible;
  EXPECT_TRUE(covers(v, o, 1.0));
}

TEST(CandidateChecks, PurityAndViolationsAreJudgedAgainstTheirLimits) {
  VerifyStageOptions o;
  o.min_purity = 0.75;
  o.max_violation_ratio = 0.15;
  Verification v = good_verification();
  v.explained = 76;  // of 100 in the box
  EXPECT_TRUE(passes(v, o));
  v.explained = 74;
  EXPECT_FALSE(passes(v, o));
  v = good_verification();
  v.violations = 14;  // per 100 explained
  EXPECT_TRUE(passes(v, o));
  v.violations = 16;
  EXPECT_FALSE(passes(v, o));
}

TEST(CandidateChecks, ASingleViewFailsWhenTheScannerLookedThroughTooMuch) {
  VerifyStageOptions o;
  o.max_seen_through = 0.3;
  Verification v = good_verification();
  v.visibility_tested = 400;
  v.visible = 100;
  v.visible_covered = 100;
  v.seen_through = 29;
  EXPECT_TRUE(passes(v, o));
  v.seen_through = 31;
  EXPECT_FALSE(passes(v, o));
  // Without a viewpoint the count means nothing.
  v.visibility_tested = 0;
  EXPECT_TRUE(passes(v, o));
}

TEST(CandidateChecks, NearKnownFindsKeptAndRejectedObjectsOfTheSameTemplate) {
  HandScene s({box_model(), box_model()});
  ReconstructedObject kept;
  kept.model = 0;
  kept.pose = test::tilted_pose();
  s.kept.push_back(kept);
  const Eigen::Vector3d kept_center = kept.pose.apply(0.5 * (kBoxLo + kBoxHi));
  const Eigen::Vector3d rejected_center(1.0, -1.0, 0.5);
  s.rejected.push_back({0, rejected_center});
  add_far_point(s);
  const double diameter = 0.3;
  const double reach = s.options.verify.duplicate_fraction * diameter;
  const Eigen::Vector3d away = Eigen::Vector3d(1, 2, -2) / 3.0;
  const SceneView view = s.view();
  for (const Eigen::Vector3d& c : {kept_center, rejected_center}) {
    EXPECT_TRUE(near_known(view, 0, c + 0.95 * reach * away, diameter));
    EXPECT_FALSE(near_known(view, 0, c + 1.05 * reach * away, diameter));
    // Another template may stand there.
    EXPECT_FALSE(near_known(view, 1, c, diameter));
  }
}

/// Where a box template at half scale, kept's axes, overlaps a kept box at the identity with
/// share `overlap` of its surface deeper than `depth` inside it: its center slides along x until
/// its x-low face (inside) and that much of its sides lie left of the kept box's x-high face
/// less depth.
Similarity half_box_overlapping(double overlap, double depth) {
  const Eigen::Vector3d size = 0.5 * (kBoxHi - kBoxLo);
  const double end_face = size.y() * size.z(), perimeter = 2.0 * (size.y() + size.z());
  const double area = 2.0 * end_face + perimeter * size.x();
  const double inside_length = (overlap * area - end_face) / perimeter;
  EXPECT_GT(inside_length, 0.0);
  EXPECT_LT(inside_length, size.x());
  Similarity pose;
  pose.scale = 0.5;
  pose.translation.x() = kBoxHi.x() - depth - inside_length + 0.5 * size.x();
  return pose;
}

TEST(CandidateChecks, OverlapsKeptWhenMoreOfItsSurfaceLiesDeepInsideAKeptBox) {
  HandScene s;
  ReconstructedObject kept;
  kept.model = 0;
  s.kept.push_back(kept);
  add_far_point(s);
  const double depth = s.options.verify.inside_depth_fraction * box_model().priors.delta;
  s.options.verify.max_overlap_fraction = 0.5;
  const SceneView view = s.view();
  EXPECT_TRUE(overlaps_kept(view, box_model(), half_box_overlapping(0.75, depth)));
  EXPECT_FALSE(overlaps_kept(view, box_model(), half_box_overlapping(0.25, depth)));
  s.options.verify.max_overlap_fraction = 0.1;
  EXPECT_TRUE(overlaps_kept(view, box_model(), half_box_overlapping(0.25, depth)));
  // Entirely inside, but far from any kept object: the kept one is elsewhere.
  s.kept.front().pose.translation = Eigen::Vector3d(2.0, 0.0, 0.0);
  EXPECT_FALSE(overlaps_kept(view, box_model(), half_box_overlapping(0.75, depth)));
  s.kept.clear();
  EXPECT_FALSE(overlaps_kept(view, box_model(), Similarity{}));
}

TEST(CandidateChecks, SinksIntoGroundWhenLoweredMoreThanTheDepthUnderTheFloor) {
  HandScene s;
  const double delta = box_model().priors.delta;
  const Similarity resting = test::tilted_pose();
  // The floor under the box, in the box's frame the plane z = kBoxLo.z facing +z.
  DominantPlane floor;
  floor.normal = resting.apply_normal(Eigen::Vector3d::UnitZ());
  floor.offset = -floor.normal.dot(resting.apply(Eigen::Vector3d(0, 0, kBoxLo.z())));
  const auto lowered = [&](double by) {
    Similarity p = resting;
    p.translation -= by * floor.normal;
    return p;
  };
  add_far_point(s);
  const SceneView view = s.view();
  EXPECT_FALSE(sinks_into_ground(view, box_model(), lowered(1.5 * delta), delta)) << "no floor was removed";
  s.prepared.ground_plane = floor;
  ASSERT_EQ(s.options.verify.below_ground_depth_fraction, 1.0);
  EXPECT_FALSE(sinks_into_ground(view, box_model(), resting, delta));
  EXPECT_FALSE(sinks_into_ground(view, box_model(), lowered(0.9 * delta), delta));
  // Lowered by more than delta the bottom face (24% of the surface) lies deeper than delta.
  EXPECT_TRUE(sinks_into_ground(view, box_model(), lowered(1.1 * delta), delta));
  // Lowered by 1.5 delta, the bottom and the sides' lowest 0.5 delta: 28%.
  EXPECT_TRUE(sinks_into_ground(view, box_model(), lowered(1.5 * delta), delta));
  s.options.verify.max_below_ground = 0.4;
  EXPECT_FALSE(sinks_into_ground(view, box_model(), lowered(1.5 * delta), delta));
  s.options.verify.max_below_ground = 1.0;  // no test
  EXPECT_FALSE(sinks_into_ground(view, box_model(), lowered(10 * delta), delta));
}

/// Grid points over every face of the box (1 cm in from the edges) at height `out` over the
/// face (negative: under it), placed by pose; returns their indices.
Indices add_shell(test::TestCloud& cloud, double out, const Similarity& pose) {
  Indices added;
  for (int f = 0; f < 6; ++f) {
    const test::OrientedPoints g = test::box_face_grid(kBoxLo, kBoxHi, f, 0.02, 0.01, -out);
    const std::int32_t first = cloud.add(g, pose);
    for (std::int32_t k = 0; k < g.size(); ++k) added.push_back(first + k);
  }
  return added;
}

Indices sorted(Indices a) {
  std::sort(a.begin(), a.end());
  return a;
}

Indices joined(std::initializer_list<const Indices*> parts) {
  Indices out;
  for (const Indices* p : parts) out.insert(out.end(), p->begin(), p->end());
  return sorted(out);
}

TEST(CandidateChecks, RemovedPointsFollowTheRemoveStagesModeMarginAndDistance) {
  HandScene s;
  const Similarity pose = test::tilted_pose();
  const double delta = box_model().priors.delta;
  // The surface's points a tenth of a millimeter inside; two shells 4 and 15 mm out.
  Indices surface = add_shell(s.cloud, -1e-4, pose);
  const Indices near = add_shell(s.cloud, 0.004, pose), far = add_shell(s.cloud, 0.015, pose);
  // Taken points are never taken again.
  s.cloud.deactivate(surface.front());
  surface.erase(surface.begin());
  ASSERT_EQ(s.options.remove.fraction, 0.5);  // 0.5 delta = 6.2 mm: takes the 4 mm shell, not the 15 mm one
  ASSERT_GT(0.5 * delta, 0.004);
  ASSERT_LT(0.5 * delta, 0.015);

  struct Case {
    RemovalMode mode;
    double fraction, margin, distance, noise_distance;
    Indices expected;
  };
  const std::vector<Case> cases{
      {RemovalMode::BoundingBox, 0.5, 0.0, 0.0, 0.0, joined({&surface, &near})},
      {RemovalMode::BoundingBox, 0.2, 0.0, 0.0, 0.0, joined({&surface})},
      {RemovalMode::BoundingBox, 0.5, 0.02, 0.0, 0.0, joined({&surface, &near, &far})},
      {RemovalMode::Surface, 0.5, 0.02, 0.0, 0.0, joined({&surface, &near})},
      {RemovalMode::Surface, 0.5, 0.02, 0.003, 0.0, joined({&surface})},
      {RemovalMode::Surface, 0.5, 0.02, 0.02, 0.0, joined({&surface, &near, &far})},
      {RemovalMode::Surface, 0.5, 0.002, 0.02, 0.0, joined({&surface})},  // the box grown by 2 mm holds no shell
      // With noise the derived lengths widen to what it allows for; given ones stay.
      {RemovalMode::BoundingBox, 0.5, 0.0, 0.0, 0.02, joined({&surface, &near, &far})},
      {RemovalMode::BoundingBox, 0.5, 0.003, 0.0, 0.02, joined({&surface})},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    s.options.remove.mode = c.mode;
    s.options.remove.fraction = c.fraction;
    s.options.remove.margin = c.margin;
    s.options.remove.distance = c.distance;
    s.prepared.least_test_distance = c.noise_distance;
    const SceneView view = s.view();
    const Indices removed = sorted(removed_points(view, box_model(), pose, delta));
    EXPECT_EQ(removed, c.expected) << "case " << k;
    RemovalOptions ro;
    ro.mode = c.mode;
    ro.margin = c.margin > 0.0 ? c.margin : std::max(c.fraction * delta, c.noise_distance);
    ro.distance = c.distance > 0.0 ? c.distance : std::max(c.fraction * delta, c.noise_distance);
    EXPECT_EQ(removed, sorted(points_to_remove(view.cloud, box_model(), pose, ro))) << "case " << k;
  }
}

}  // namespace
}  // namespace infermod
