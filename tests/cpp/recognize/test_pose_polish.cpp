// polish_pose: a posed template slid along its own axes while that makes it account for its
// region better.
#include <gtest/gtest.h>

#include "infermod/recognize/pose_polish.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

/// A box seen only from above and from +x (top and one side, sampled just under the
/// surface): nothing stops point-to-plane fitting from sliding it along y.
test::TestCloud two_faces(const Similarity& truth) {
  test::TestCloud cloud;
  for (const int f : {5, 1}) cloud.add(test::box_face_grid(test::kBoxLo, test::kBoxHi, f, 0.002, 0.0, 1e-5), truth);
  return cloud;
}

VerificationOptions verification() {
  VerificationOptions o;
  o.fit_distance = 0.003;
  o.inside_depth = 0.006;
  return o;
}

/// Where pose sits relative to truth, along the template's own axes.
Eigen::Vector3d offset(const Similarity& pose, const Similarity& truth) {
  return truth.rotation.transpose() * (pose.translation - truth.translation);
}

TEST(PosePolish, SlidesAPartlySeenBoxBackAlongTheAxisItsFacesLeaveOpen) {
  const Similarity truth = test::tilted_pose();
  test::TestCloud cloud = two_faces(truth);
  const CloudView cv = cloud.view();
  Similarity start = truth;
  start.translation += 0.023 * truth.rotation.col(1);
  PosePolishOptions o;
  o.steps = {0.01, 0.004};
  const PolishedPose p = polish_pose(cv, box_model(), start, verification(), o);
  const Eigen::Vector3d d = offset(p.pose, truth);
  EXPECT_LE(std::abs(d.y()), o.steps.back()) << "left " << d.y() << " m off along y";
  // Sliding along x or z would move a seen face off its points.
  EXPECT_NEAR(d.x(), 0.0, 1e-12);
  EXPECT_NEAR(d.z(), 0.0, 1e-12);
  EXPECT_LT(rotation_angle_degrees(p.pose.rotation, truth.rotation), 1e-9);
  // 0.023 m back to within 4 mm takes at least two 1 cm slides (and at most two more short ones).
  EXPECT_GE(p.moves, 2);
  EXPECT_LE(p.moves, 2 + 2 + 1);
  const Verification before = verify_object(cv, box_model(), start, verification());
  EXPECT_GT(p.verification.quality(), before.quality());
  // The reported verification is the polished pose's own.
  const Verification after = verify_object(cv, box_model(), p.pose, verification());
  EXPECT_EQ(p.verification.explained, after.explained);
  EXPECT_EQ(p.verification.in_box, after.in_box);
}

TEST(PosePolish, NoStepsOrNoMovesLeaveThePoseAlone) {
  const Similarity truth = test::tilted_pose();
  test::TestCloud cloud = two_faces(truth);
  const CloudView cv = cloud.view();
  Similarity start = truth;
  start.translation += 0.023 * truth.rotation.col(1);
  PosePolishOptions none;
  PosePolishOptions stuck;
  stuck.steps = {0.01};
  stuck.max_moves = 0;
  const Verification v = verify_object(cv, box_model(), start, verification());
  for (const PosePolishOptions& o : {none, stuck}) {
    const PolishedPose p = polish_pose(cv, box_model(), start, verification(), o);
    EXPECT_EQ(p.moves, 0);
    EXPECT_EQ(p.pose.translation, start.translation);
    EXPECT_EQ(p.pose.rotation, start.rotation);
    EXPECT_EQ(p.verification.explained, v.explained);
    EXPECT_EQ(p.verification.in_box, v.in_box);
  }
}

TEST(PosePolish, TruePoseStaysPut) {
  const Similarity truth = test::tilted_pose();
  test::TestCloud cloud = two_faces(truth);
  PosePolishOptions o;
  o.steps = {0.01, 0.004};
  const PolishedPose p = polish_pose(cloud.view(), box_model(), truth, verification(), o);
  EXPECT_EQ(p.moves, 0);
  EXPECT_LT(offset(p.pose, truth).norm(), 1e-12);
}

}  // namespace
}  // namespace infermod
