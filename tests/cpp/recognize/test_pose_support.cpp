// pose_support: how many of a fixed subset of a posed template's samples land on cloud points
// with agreeing normals.
#include <gtest/gtest.h>

#include "infermod/recognize/pose_support.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

/// The template's own dense samples posed by pose: every sample has a cloud point exactly on it.
test::TestCloud own_samples(const TemplateModel& model, const Similarity& pose) {
  test::TestCloud cloud;
  cloud.add(model.dense, model.dense_normals, pose);
  return cloud;
}

/// What the doc promises: every (dense_count / samples)-th dense sample, from the first.
int samples_tested(const TemplateModel& model, int samples) {
  const auto dense = static_cast<int>(model.dense.rows());
  const int step = std::max(1, dense / samples);
  return (dense + step - 1) / step;
}

TEST(PoseSupport, TruePoseIsSupportedEverywhere) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud = own_samples(model, pose);
  for (const int samples : {120, 7}) {
    const PoseSupport s = pose_support(cloud.view(), model, pose, 0.002, samples);
    EXPECT_EQ(s.tested, samples_tested(model, samples)) << samples << " samples";
    EXPECT_EQ(s.supported, s.tested) << samples << " samples";
    EXPECT_DOUBLE_EQ(s.fraction(), 1.0);
  }
}

TEST(PoseSupport, PoseShiftedOffEveryFaceIsNotSupported) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud = own_samples(model, pose);
  const double distance = 0.002;
  // Moved by a along each template axis at once, every face leaves its own plane by a (a box
  // has no direction to slide in that keeps all its faces on themselves), and the only cloud
  // points with normals within 60 degrees of a face's are on that face.
  for (const double a : {1.5 * distance, 5.0 * distance}) {
    Similarity shifted = pose;
    shifted.translation += pose.rotation * Eigen::Vector3d(a, a, a);
    const PoseSupport s = pose_support(cloud.view(), model, shifted, distance);
    EXPECT_EQ(s.tested, samples_tested(model, 120));
    EXPECT_EQ(s.supported, 0) << "shift " << a;
  }
  // Within the distance of the truth it is still (almost) all supported: the distance is
  // the test's only slack.
  Similarity near = pose;
  near.translation += pose.rotation * Eigen::Vector3d(1, 1, 1) * (0.4 * distance / std::sqrt(3.0));
  EXPECT_GT(pose_support(cloud.view(), model, near, distance).fraction(), 0.95);
}

TEST(PoseSupport, FlippedNormalsSupportNothing) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud = own_samples(model, pose);
  cloud.flip_normals();
  const PoseSupport s = pose_support(cloud.view(), model, pose, 0.002);
  EXPECT_EQ(s.tested, samples_tested(model, 120));
  EXPECT_EQ(s.supported, 0);
  EXPECT_EQ(s.fraction(), 0.0);
}

TEST(PoseSupport, RemovedPointsSupportNothing) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud = own_samples(model, pose);
  for (std::int32_t i = 0; i < cloud.size(); ++i) cloud.deactivate(i);
  EXPECT_EQ(pose_support(cloud.view(), model, pose, 0.002).supported, 0);
}

}  // namespace
}  // namespace infermod
