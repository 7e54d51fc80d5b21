// estimate_object_pose (recognize/object_pose.h): one pose from the fitted patches' transforms
// (Umeyama over the patch centers), then whole-template ICP, against known poses.
#include <gtest/gtest.h>

#include "infermod/recognize/object_pose.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

/// Every prior fitted at pose, except every third, left inferred at a pose far from it (which
/// must not count).
StructureResult fitted_at(const Similarity& pose) {
  const auto n = static_cast<std::size_t>(box_model().priors.size());
  StructureResult s;
  s.state.assign(n, NodeState::Fitted);
  s.transforms.assign(n, pose);
  Similarity elsewhere;
  elsewhere.translation = Eigen::Vector3d(1.0, 2.0, 3.0);
  for (std::size_t i = 0; i < n; i += 3) s.state[i] = NodeState::Inferred, s.transforms[i] = elsewhere;
  s.fitted = static_cast<int>(n - (n + 2) / 3);
  return s;
}

void expect_pose_near(const Similarity& got, const Similarity& want, double tolerance) {
  EXPECT_NEAR(got.scale, want.scale, tolerance);
  EXPECT_LT((got.rotation - want.rotation).cwiseAbs().maxCoeff(), tolerance) << got.rotation << "\nvs\n"
                                                                             << want.rotation;
  EXPECT_LT((got.translation - want.translation).norm(), tolerance) << got.translation.transpose();
}

/// A cloud that ICP never reaches: only the Umeyama step decides.
struct FarCloud {
  test::TestCloud cloud;
  FarCloud() { cloud.add_point(Eigen::Vector3d(50, 50, 50), Eigen::Vector3d::UnitZ()); }
};

ObjectPoseOptions no_icp(bool estimate_scale = false) {
  ObjectPoseOptions o;
  o.estimate_scale = estimate_scale;
  o.icp.iterations = 0;
  return o;
}

TEST(ObjectPose, FittedPatchCentersGiveTheirCommonPose) {
  FarCloud far;
  const Similarity truth = test::tilted_pose();
  const ObjectPose p = estimate_object_pose(far.cloud.view(), box_model(), fitted_at(truth), 1.0, no_icp());
  expect_pose_near(p.pose, truth, 1e-6);
  EXPECT_EQ(p.pairs, 0);
}

TEST(ObjectPose, ScaleIsTheGivenOneUnlessEstimated) {
  FarCloud far;
  Similarity truth = test::tilted_pose();
  truth.scale = 1.2;
  const StructureResult s = fitted_at(truth);
  expect_pose_near(estimate_object_pose(far.cloud.view(), box_model(), s, 1.0, no_icp(true)).pose, truth, 1e-6);
  expect_pose_near(estimate_object_pose(far.cloud.view(), box_model(), s, 1.2, no_icp()).pose, truth, 1e-6);
  // Held at 1, the rotation is still the patches' (the least-squares rotation does not depend
  // on the scale).
  const ObjectPose held = estimate_object_pose(far.cloud.view(), box_model(), s, 1.0, no_icp());
  EXPECT_EQ(held.pose.scale, 1.0);
  EXPECT_LT((held.pose.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ObjectPose, FewerThanThreeFittedPriorsTakeTheRootsTransform) {
  FarCloud far;
  const auto n = static_cast<std::size_t>(box_model().priors.size());
  ASSERT_GE(n, 8u);
  Similarity root = test::tilted_pose(), other;
  other.rotation = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  other.translation = Eigen::Vector3d(-0.4, 0.1, 0.0);
  StructureResult s;
  s.state.assign(n, NodeState::Inferred);
  s.transforms.assign(n, other);
  s.state[2] = NodeState::Fitted;
  s.transforms[2] = root;
  Similarity want = root;
  want.scale = 1.1;  // the given scale
  expect_pose_near(estimate_object_pose(far.cloud.view(), box_model(), s, 1.1, no_icp()).pose, want, 1e-12);
  // A second fitted prior (numbered after the root) is not enough for a fit either.
  s.state[7] = NodeState::Fitted;
  expect_pose_near(estimate_object_pose(far.cloud.view(), box_model(), s, 1.1, no_icp()).pose, want, 1e-12);
  // With three the fit takes over: all three at the root's pose give that pose.
  s.state[5] = NodeState::Fitted;
  s.transforms[5] = root;
  s.transforms[7] = root;
  expect_pose_near(estimate_object_pose(far.cloud.view(), box_model(), s, 1.0, no_icp()).pose, root, 1e-6);
}

/// The template's own dense samples (with their normals) placed by pose: a cloud a right pose
/// fits exactly.
test::TestCloud exact_samples(const Similarity& pose) {
  test::TestCloud cloud;
  cloud.add(box_model().dense, box_model().dense_normals, pose);
  return cloud;
}

ObjectPoseOptions with_icp() {
  ObjectPoseOptions o;
  o.icp.iterations = 15;
  o.icp.max_distance = 0.2 * box_model().priors.delta;
  o.icp.initial_max_distance = 0.01;
  return o;
}

TEST(ObjectPose, IcpOnTheTemplatesOwnSamplesKeepsTheRightPose) {
  const Similarity truth = test::tilted_pose();
  test::TestCloud cloud = exact_samples(truth);
  const ObjectPose p = estimate_object_pose(cloud.view(), box_model(), fitted_at(truth), 1.0, with_icp());
  // The cloud holds the samples in single precision.
  expect_pose_near(p.pose, truth, 1e-5);
  EXPECT_EQ(p.pairs, box_model().dense.rows()) << "every sample pairs with its own image";
  EXPECT_LT(p.rms, 1e-6);
}

TEST(ObjectPose, IcpPullsAPoseOffByMillimetersOntoTheSamples) {
  const Similarity truth = test::tilted_pose();
  test::TestCloud cloud = exact_samples(truth);
  Similarity nudge;
  nudge.rotation = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  nudge.translation = Eigen::Vector3d(0.002, -0.001, 0.0015);
  const Similarity start = nudge.compose(truth);
  ASSERT_GT((start.translation - truth.translation).norm(), 0.002);
  const ObjectPose p = estimate_object_pose(cloud.view(), box_model(), fitted_at(start), 1.0, with_icp());
  EXPECT_LT(test::box_corner_error(p.pose, truth), 1e-4);
  EXPECT_LT(rotation_angle_degrees(p.pose.rotation, truth.rotation), 0.05);
}

}  // namespace
}  // namespace infermod
