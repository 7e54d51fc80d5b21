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
    EXPECT_LT(m.add, 1e-9);    // corresponding points coincide
    EXPECT_LT(m.mssd, 1e-9);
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
  EXPECT_GT(r.truth[2].add, r.truth[2].add_s);  // corresponding points are never nearer than closest ones
  EXPECT_NEAR(r.truth[2].rotation_error_deg, 20.0, 1e-6);
  EXPECT_EQ(r.wrong_orientation, 1);
  EXPECT_EQ(r.correct, 2);
  EXPECT_NEAR(r.precision, 2.0 / 3.0, 1e-12);
}

TEST(Match, TwentyDegreesAboutTheCenterOfACompactBoxPassesClosestPointAddS) {
  // Pins the leniency of closest-point ADD-S at 10% of the diameter (the metric before issue 18,
  // still selectable): a turn of 20 degrees about the center of a compact box passes.
  MatchFixture f;
  const auto truth = f.truth();
  auto found = MatchFixture::found_from(truth);
  found[0].pose.topLeftCorner<3, 3>() = rot(20, {0, 0, 1}) * found[0].pose.topLeftCorner<3, 3>();
  MatchOptions adds;
  adds.metric = PoseMetric::AddS;
  const MatchResult r = match_objects(truth, found, f.t, adds);
  EXPECT_EQ(r.truth[0].outcome, TruthOutcome::Correct);
  EXPECT_NEAR(r.truth[0].rotation_error_deg, 20.0, 1e-6);
  // Standing the box on its end (90 degrees about its short axis) is not.
  found[0].pose.topLeftCorner<3, 3>() = truth[0].pose.topLeftCorner<3, 3>() * rot(90, {0, 1, 0});
  EXPECT_EQ(match_objects(truth, found, f.t, adds).truth[0].outcome, TruthOutcome::WrongOrientation);
}

// A compact template without symmetry, turned by 45 degrees about its center.
struct BumpedFixture {
  TemplateSet t;
  std::vector<SceneObject> truth;
  BumpedFixture() {
    t.names = {"bumped"};
    t.meshes = {test::bumped_box_mesh()};
    truth = {{"bumped", compose_pose(1.0, rot(30, {1, 2, 3}), {0, 0, 0.5})}};
  }
  // The true pose followed by a turn of deg about axis (scene frame) through the template's
  // bounding-box center.
  std::vector<FoundObject> turned(double deg, const Eigen::Vector3d& axis) const {
    const Eigen::Vector3d lo = t.meshes[0].vertices.colwise().minCoeff().transpose().cast<double>();
    const Eigen::Vector3d hi = t.meshes[0].vertices.colwise().maxCoeff().transpose().cast<double>();
    const Eigen::Vector3d c = truth[0].pose.topLeftCorner<3, 3>() * (0.5 * (lo + hi)) + truth[0].pose.topRightCorner<3, 1>();
    Pose turn = Pose::Identity();
    turn.topLeftCorner<3, 3>() = rot(deg, axis);
    turn.topRightCorner<3, 1>() = c - rot(deg, axis) * c;
    return {{"bumped", turn * truth[0].pose, "", 1.0}};
  }
};

TEST(Match, AsymmetricTemplateTurnedFortyFiveDegreesIsWrongUnderTheStrictMetric) {
  BumpedFixture f;
  const auto found = f.turned(45, {0, 0, 1});
  const MatchResult strict = match_objects(f.truth, found, f.t);
  EXPECT_TRUE(strict.symmetries.at("bumped").none());
  EXPECT_EQ(strict.truth[0].outcome, TruthOutcome::WrongOrientation);
  EXPECT_GT(strict.truth[0].add, 0.1);
  EXPECT_EQ(strict.f1, 0.0);
  // Closest-point ADD-S calls the same pose correct: the leniency issue 18 is about.
  MatchOptions adds;
  adds.metric = PoseMetric::AddS;
  const MatchResult lenient = match_objects(f.truth, found, f.t, adds);
  EXPECT_EQ(lenient.truth[0].outcome, TruthOutcome::Correct);
  EXPECT_LT(lenient.truth[0].add_s, 0.1);
  EXPECT_NEAR(lenient.truth[0].add, strict.truth[0].add, 1e-12);  // both metrics are reported either way
}

TEST(Match, BoxHalfTurnAboutASymmetryAxisIsCorrectQuarterTurnAboutItsLongAxisIsNot) {
  MatchFixture f;
  const auto truth = f.truth();
  auto found = MatchFixture::found_from(truth);
  // The box template [-0.5, 0.5] x [-0.3, 0.3] x [-0.15, 0.15] is centered at its origin.
  found[0].pose.topLeftCorner<3, 3>() = truth[0].pose.topLeftCorner<3, 3>() * rot(180, {1, 0, 0});
  MatchResult r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.symmetries.at("box").discrete.size(), 4u);
  EXPECT_EQ(r.truth[0].outcome, TruthOutcome::Correct);
  EXPECT_LT(r.truth[0].add, 0.01);
  EXPECT_LT(r.truth[0].mssd, 0.01);
  EXPECT_NEAR(r.truth[0].rotation_error_deg, 180.0, 1e-4);  // not symmetry-aware
  // A quarter turn about x swaps the 0.6 and 0.3 sides.
  found[0].pose.topLeftCorner<3, 3>() = truth[0].pose.topLeftCorner<3, 3>() * rot(90, {1, 0, 0});
  r = match_objects(truth, found, f.t);
  EXPECT_EQ(r.truth[0].outcome, TruthOutcome::WrongOrientation);
  EXPECT_GT(r.truth[0].add, 0.1);
}

TEST(Match, AverageRecallOfMssdByHand) {
  // Two true bumped boxes; the found ones are the true poses shifted by 0.17 and 0.42 of the
  // diameter. A shift moves every vertex by its length, so MSSD is the shift (no symmetry can
  // undo it): the first passes the thresholds 0.20 .. 0.50 (7 of 10), the second 0.45 and 0.50
  // (2 of 10). AR = (7 + 2) / 2 / 10 = 0.45.
  BumpedFixture f;
  f.truth.push_back({"bumped", compose_pose(1.0, rot(-70, {0, 1, 1}), {3, 0, 0.5})});
  const double d = mesh_diameter(f.t.meshes[0]);
  std::vector<FoundObject> found;
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, 2) / 3;
  for (std::size_t j = 0; j < 2; ++j) {
    Pose p = f.truth[j].pose;
    p.topRightCorner<3, 1>() += (j == 0 ? 0.17 : 0.42) * d * dir;
    found.push_back({"bumped", p, "", 1.0 - 0.1 * j});
  }
  const MatchResult r = match_objects(f.truth, found, f.t);
  EXPECT_NEAR(r.truth[0].mssd, 0.17, 1e-6);
  EXPECT_NEAR(r.truth[1].mssd, 0.42, 1e-6);
  const double expected[kRecallThresholds] = {0, 0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 1, 1};
  for (int k = 0; k < kRecallThresholds; ++k) EXPECT_DOUBLE_EQ(r.recall_mssd[k], expected[k]) << k;
  EXPECT_NEAR(r.average_recall, 0.45, 1e-12);
  EXPECT_EQ(r.correct, 0);  // ADD = 0.17 and 0.42 of the diameter: neither is below 0.1
}

TEST(Match, AverageRecallOfMspdByHand) {
  // The true bumped box 3 in front of the camera; the found one shifted sideways by dx, which
  // moves each vertex's image by fx dx / z: MSPD = fx dx / (the nearest vertex's depth).
  BumpedFixture f;
  f.truth[0].pose.topRightCorner<3, 1>() = Eigen::Vector3d(0.2, -0.1, 3.0);
  const PinholeCamera cam{600, 600, 320, 240, 640};
  double nearest = HUGE_VAL;
  for (Eigen::Index v = 0; v < f.t.meshes[0].vertices.rows(); ++v)
    nearest = std::min(nearest, (f.truth[0].pose * f.t.meshes[0].vertices.row(v).cast<double>().transpose().homogeneous()).z());
  const double dx = 12.0 * nearest / 600;  // 12 pixels at the nearest vertex
  Pose p = f.truth[0].pose;
  p(0, 3) += dx;
  MatchOptions o;
  o.camera = cam;
  const MatchResult r = match_objects(f.truth, {{"bumped", p, "", 1.0}}, f.t, o);
  EXPECT_NEAR(r.truth[0].mspd, 12.0, 1e-6);
  // Thresholds 5, 10, 15 .. 50 pixels: passed from 15 on (8 of 10).
  ASSERT_EQ(r.recall_mspd.size(), static_cast<std::size_t>(kRecallThresholds));
  for (int k = 0; k < kRecallThresholds; ++k) EXPECT_DOUBLE_EQ(r.recall_mspd[k], k >= 2 ? 1.0 : 0.0) << k;
  EXPECT_NEAR(r.average_recall_mspd, 0.8, 1e-12);
  // Without a camera there is none.
  const MatchResult plain = match_objects(f.truth, {{"bumped", p, "", 1.0}}, f.t);
  EXPECT_TRUE(plain.recall_mspd.empty());
  EXPECT_EQ(plain.truth[0].mspd, -1);
}

TEST(Match, UnknownMetricNameIsAnError) {
  EXPECT_EQ(parse_pose_metric("add-s"), PoseMetric::AddS);
  try {
    parse_pose_metric("adds");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("strict"), std::string::npos);
  }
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
  EXPECT_TRUE(r.symmetries.at("can").continuous);
  EXPECT_LT(r.truth[1].add_s, 0.02);
  EXPECT_LT(r.truth[1].add, 0.005);   // the continuous axis forgives the turn (the mesh has 64 sides)
  EXPECT_LT(r.truth[1].mssd, 0.01);
  EXPECT_NEAR(r.truth[1].rotation_error_deg, 73.0, 1e-6);  // not symmetry-aware, reported as is
  // Any angle: a turn of 173.5 degrees and one of 11 as well.
  for (double deg : {173.5, 11.0}) {
    found[1].pose.topLeftCorner<3, 3>() = truth[1].pose.topLeftCorner<3, 3>() * rot(deg, {0, 0, 1});
    EXPECT_EQ(match_objects(truth, found, f.t).truth[1].outcome, TruthOutcome::Correct) << deg;
  }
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
