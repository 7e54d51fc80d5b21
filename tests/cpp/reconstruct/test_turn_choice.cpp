// The half-turn choice of the compete stage (reconstruct/turn_choice.h): a block with a notch
// in one end of its top looks almost the same turned end for end; one view of the notch tells
// the true pose from its turn.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/cloud_preparation.h"
#include "infermod/reconstruct/turn_choice.h"
#include "infermod/scan/simulate_scan.h"
#include "reconstruct/reconstruct_test_helpers.h"

namespace infermod {
namespace {

/// A 20 x 12 x 8 cm block, z from 0 to 8 cm, with a 3 cm long, 1.5 cm deep notch along the top
/// of its +x end.
Mesh notched_end_block() {
  return test::prism_mesh({{-0.1f, 0}, {0.1f, 0}, {0.1f, 0.065f}, {0.07f, 0.065f}, {0.07f, 0.08f}, {-0.1f, 0.08f}}, 0.12f);
}

const TemplateModel& notched_end_model() {
  static const TemplateModel model = [] {
    TemplateModelOptions o;
    o.dense_samples = 20000;
    return prepare_template("notched end", notched_end_block(), o);
  }();
  return model;
}

/// Mean distance between the template's vertices placed by a and by b: ADD, with no symmetry
/// (the block has none).
double add_error(const Similarity& a, const Similarity& b) {
  const Mesh m = notched_end_block();
  double sum = 0.0;
  for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) {
    const Eigen::Vector3d x = m.vertices.row(v).transpose().cast<double>();
    sum += (a.apply(x) - b.apply(x)).norm();
  }
  return sum / static_cast<double>(m.vertices.rows());
}

/// The block at the origin scanned once from above its notched end, with the scan's depth map.
struct OneViewOfTheNotch {
  test::HandScene scene{{notched_end_model()}};
  std::unique_ptr<VisibilityMap> map;
  Similarity truth;  // the identity: the block stands where its mesh is

  OneViewOfTheNotch() {
    scene.options.compete.half_turns = true;
    ScanOptions so;
    so.viewpoints = {Eigen::Vector3f(0.5f, -0.3f, 0.45f)};
    so.targets = {Eigen::Vector3f(0, 0, 0.04f)};
    so.resolution = 160;
    so.ground = false;
    const ScanResult scan = simulate_scan({notched_end_block()}, so);
    scene.cloud.add(scan.cloud.positions.cast<double>(), scan.cloud.normals.cast<double>());
    const KdTree tree(scan.cloud.positions);
    scene.prepared.density = measure_cloud_density(scan.cloud.positions, tree);
    map = std::make_unique<VisibilityMap>(scan.cloud.positions, so.viewpoints[0], scene.prepared.density);
  }

  SceneView view() {
    SceneView v = scene.view();
    v.cloud.visibility = map.get();
    return v;
  }

  ReconstructedObject candidate_at(const Similarity& pose) {
    const SceneView v = view();
    const double delta = notched_end_model().priors.delta;
    ReconstructedObject c;
    c.model = 0;
    c.template_name = notched_end_model().name;
    c.pose = pose;
    c.verification = verify_object(v.cloud, notched_end_model(), pose, verification_options(v, delta));
    c.removed_points = removed_points(v, notched_end_model(), pose, delta);
    return c;
  }
};

/// truth turned end for end: half-way about the vertical axis through the block's middle.
Similarity turned_end_for_end(const Similarity& truth) {
  Similarity turn;
  turn.rotation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return truth.compose(turn);
}

TEST(TurnChoice, OnlyHalfTurnsThatAreNotSymmetriesAreTried) {
  // The box's three half turns are its symmetries, and the can's turns about its axis and its
  // flips are too. The notched block's end-for-end turn moves the notch to the other end (its
  // axes lean a few degrees: the notch moves its second moments).
  EXPECT_TRUE(asymmetric_half_turns(test::box_model()).empty());
  EXPECT_TRUE(asymmetric_half_turns(test::coarse_can_model()).empty());
  const std::vector<Eigen::Matrix3d> turns = asymmetric_half_turns(notched_end_model());
  ASSERT_FALSE(turns.empty());
  const Eigen::Matrix3d end_for_end = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double nearest = 180.0;
  for (const Eigen::Matrix3d& r : turns) {
    EXPECT_NEAR(rotation_angle_degrees(r, Eigen::Matrix3d::Identity()), 180.0, 1e-6);
    nearest = std::min(nearest, rotation_angle_degrees(r, end_for_end));
  }
  EXPECT_LT(nearest, 5.0);
}

TEST(TurnChoice, TheSeenNotchTurnsACandidateBackEndForEnd) {
  OneViewOfTheNotch s;
  const ReconstructedObject wrong = s.candidate_at(turned_end_for_end(s.truth));
  ASSERT_GT(add_error(wrong.pose, s.truth), 0.05);
  const ReconstructedObject got = choose_turn(s.view(), wrong);
  EXPECT_TRUE(got.turned);
  EXPECT_LT(add_error(got.pose, s.truth), 0.003);
  EXPECT_GT(got.verification.visible_coverage(), wrong.verification.visible_coverage());
  EXPECT_FALSE(got.removed_points.empty());
}

TEST(TurnChoice, TheTruePoseStays) {
  OneViewOfTheNotch s;
  const ReconstructedObject right = s.candidate_at(s.truth);
  const ReconstructedObject got = choose_turn(s.view(), right);
  EXPECT_FALSE(got.turned);
  EXPECT_EQ(got.pose.matrix(), right.pose.matrix());
}

TEST(TurnChoice, NothingIsTriedWhenTheChoiceIsOffOrThereIsNoViewpoint) {
  OneViewOfTheNotch s;
  const ReconstructedObject wrong = s.candidate_at(turned_end_for_end(s.truth));
  s.scene.options.compete.half_turns = false;
  EXPECT_FALSE(choose_turn(s.view(), wrong).turned);
  s.scene.options.compete.half_turns = true;
  SceneView blind = s.view();
  blind.cloud.visibility = nullptr;
  EXPECT_FALSE(choose_turn(blind, wrong).turned);
}

}  // namespace
}  // namespace infermod
