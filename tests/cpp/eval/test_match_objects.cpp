#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "infermod/base/error.h"
#include "infermod/eval/match_objects.h"
#include "scan/shapes.h"

namespace infermod {
namespace {

Eigen::Matrix3d rot(double deg, Eigen::Vector3d axis) {
  return Eigen::AngleAxisd(deg * 3.14159265358979323846 / 180, axis.normalized()).toRotationMatrix();
}

struct MatchFixture {
  TemplateSet t;
  MatchFixture() {
    t.names = {"box", "can", "bar"};
    t.meshes = {test::box_mesh(Eigen::Vector3f(-0.5f, -0.3f, -0.15f), Eigen::Vector3f(0.5f, 0.3f, 0.15f)),
                test::cylinder_mesh(0.3f, 0.6f),
                // a bar whose template origin is at one end (x from 0 to 1)
                test::box_mesh(Eigen::Vector3f(0, -0.05f, -0.05f), Eigen::Vector3f(1, 0.05f, 0.05f))};
  }
  std::vector<SceneObject> truth() const {
    return {{"box", compose_pose(1.0, rot(30, {1, 2, 3}), {0, 0, 0.5})},
            {"can", compose_pose(1.5, rot(10, {1, 0, 0}), {2, 0, 0.5})},
            {"bar", compose_pose(1.0, rot(0, {0, 0, 1}), {0, 2, 0.5})}};
  }
  static std::vector<FoundObject> found_from(const std::vector<SceneObject>& s) {
    std::vector<FoundObject> f;
    for (const auto& o : s) f.push_back({o.template_name, o.pose, "", 1.0});
    return f;
  }
};

TEST(Match, IdentityPoseIsPerfect) {
  MatchFixture f;
  const auto truth = f.truth();
  const MatchResult r = match_objects(truth, MatchFixture::found_from(truth), f.t);
  EXPECT_EQ(r.correct, 3);
  EXPECT_EQ(r.errors(), 0);
  EXPECT_EQ(r.spurious + r.duplicates, 0);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.f1, 1.0);
  EXPECT_NEAR(r.mean_rotation_error_deg, 0.0, 1e-4);
  EXPECT_NEAR(r.mean_translation_error, 0.0, 1e-9);
  for (const auto& m : r.truth) {
    EXPECT_LT(m.add_s, 0.01);  // only the sampling of the reference surface
    EXPECT_GT(m.diameter, 0.0);
  }
  EXPECT_NEAR(r.truth[1].diameter, 1.5 * std::hypot(0.6, 0.6), 1e-3);  // scale times the can's diameter
}

TEST(Match, TwentyDegreesOffIsWrongOrientation) {
  // The bar's pose rotated by 20 degrees (translation unchanged, so it turns about its end):
  // its far end moves by sin(20 deg) of its length, mean ADD-S ~ 0.17 of the diameter.
  MatchFixture f;
  const auto truth = f.truth();
  auto found = MatchFixture::found_from(truth);
  found[2].pose.topLeftCorner<3, 3>() = rot(20, {0, 0, 1}) * found[2].pose.topLeftCorner<3, 3>();
  const MatchResult r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.truth[2].outcome, TruthOutcome::WrongOrientation);
  EXPECT_EQ(r.found[2].outcome, FoundOutcome::WrongOrientation);
  EXPECT_GT(r.truth[2].add_s, 0.1);
  EXPECT_NEAR(r.truth[2].rotation_error_deg, 20.0, 1e-6);
  EXPECT_EQ(r.wrong_orientation, 1);
  EXPECT_EQ(r.correct, 2);
  EXPECT_NEAR(r.precision, 2.0 / 3.0, 1e-12);
}

TEST(Match, TwentyDegreesAboutTheCenterOfACompactBoxPassesTheBopThreshold) {
  // Pins the documented leniency of closest-point ADD-S at 10% of the diameter.
  MatchFixture f;
  const auto truth = f.truth();
  auto found = MatchFixture::found_from(truth);
  found[0].pose.topLeftCorner<3, 3>() = rot(20, {0, 0, 1}) * found[0].pose.topLeftCorner<3, 3>();
  const MatchResult r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.truth[0].outcome, TruthOutcome::Correct);
  EXPECT_NEAR(r.truth[0].rotation_error_deg, 20.0, 1e-6);
  // Standing the box on its end (90 degrees about its short axis) is not.
  found[0].pose.topLeftCorner<3, 3>() = truth[0].pose.topLeftCorner<3, 3>() * rot(90, {0, 1, 0});
  EXPECT_EQ(match_objects(truth, found, f.t).truth[0].outcome, TruthOutcome::WrongOrientation);
}

TEST(Match, SwappedTemplateIsWrongTemplate) {
  MatchFixture f;
  const auto truth = f.truth();
  auto found = MatchFixture::found_from(truth);
  found[1].template_name = "box";  // a box where the can is
  const MatchResult r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.truth[1].outcome, TruthOutcome::WrongTemplate);
  EXPECT_EQ(r.found[1].outcome, FoundOutcome::WrongTemplate);
  EXPECT_EQ(r.wrong_template, 1);
  EXPECT_EQ(r.correct, 2);
}

TEST(Match, CylinderRotatedAboutItsAxisIsCorrect) {
  MatchFixture f;
  const auto truth = f.truth();
  auto found = MatchFixture::found_from(truth);
  // Turn the can by 73 degrees about its own axis (template z through the origin).
  found[1].pose.topLeftCorner<3, 3>() = truth[1].pose.topLeftCorner<3, 3>() * rot(73, {0, 0, 1});
  const MatchResult r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.truth[1].outcome, TruthOutcome::Correct);
  EXPECT_LT(r.truth[1].add_s, 0.02);
  EXPECT_NEAR(r.truth[1].rotation_error_deg, 73.0, 1e-6);  // not symmetry-aware, reported as is
}

TEST(Match, MissedDuplicateAndSpurious) {
  MatchFixture f;
  const auto truth = f.truth();
  std::vector<FoundObject> found = {{"box", truth[0].pose, "", 0.9},
                                    {"box", truth[0].pose, "", 0.5},  // the same object again
                                    {"can", compose_pose(1, Eigen::Matrix3d::Identity(), {10, 10, 0}), "", 0.8}};
  const MatchResult r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.correct, 1);
  EXPECT_EQ(r.found[0].outcome, FoundOutcome::Correct);
  EXPECT_EQ(r.found[1].outcome, FoundOutcome::Duplicate);
  EXPECT_EQ(r.found[2].outcome, FoundOutcome::Spurious);
  EXPECT_EQ(r.missed, 2);
  EXPECT_NEAR(r.recall, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.precision, 1.0 / 3.0, 1e-12);
  const MatchResult none = match_objects(truth, {}, f.t);
  EXPECT_EQ(none.missed, 3);
  EXPECT_EQ(none.f1, 0.0);
}

TEST(Match, UnknownTemplateIsAnError) {
  MatchFixture f;
  std::vector<FoundObject> found = {{"vase", Pose::Identity(), "", std::nullopt}};
  try {
    match_objects(f.truth(), found, f.t);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vase"), std::string::npos);
  }
}

TEST(Match, DiameterOfABox) {
  EXPECT_NEAR(mesh_diameter(test::box_mesh(Eigen::Vector3f::Zero(), Eigen::Vector3f(3, 4, 12))), 13.0, 1e-6);
}

}  // namespace
}  // namespace infermod
