// The compete stage (reconstruct/rival_challenge.h): when two candidates share a place, and
// when the challenge is skipped.
#include <gtest/gtest.h>

#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/rival_challenge.h"
#include "reconstruct/reconstruct_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

TEST(RivalChallenge, SamePlaceMeansCentersWithinTheFractionOfTheLargerDiameter) {
  const Eigen::Vector3d a(0.1, -0.2, 0.3);
  const Eigen::Vector3d dir = Eigen::Vector3d(2, -1, 2) / 3.0;
  const double fraction = 0.2;
  // The larger diameter is 0.5, either way round: the reach is 0.1.
  for (const auto& [da, db] : {std::pair{0.5, 0.25}, std::pair{0.25, 0.5}}) {
    EXPECT_TRUE(same_place(a, da, a + 0.099 * dir, db, fraction));
    EXPECT_FALSE(same_place(a, da, a + 0.101 * dir, db, fraction));
    // 0.07 is beyond the smaller diameter's reach (0.05) but within the larger's.
    EXPECT_TRUE(same_place(a + 0.07 * dir, da, a, db, fraction));
  }
  EXPECT_FALSE(same_place(a, 0.5, a, 0.5, 0.0));
}

/// A box seen on every face at truth, and a candidate for it a quarter turn off about its
/// own z axis: the box's own voted pose explains the cloud better.
struct QuarterTurnScene {
  test::HandScene scene;
  Similarity truth = test::tilted_pose();
  ReconstructedObject candidate;

  QuarterTurnScene() {
    constexpr double kSpacing = 0.006;
    scene.cloud.add(test::box_faces_grid(test::kAllFaces, kSpacing), truth);
    scene.prepared.density = 1.0 / (kSpacing * kSpacing);
    scene.pair_tables = true;
    Similarity turn;
    turn.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    candidate.model = 0;
    candidate.template_name = box_model().name;
    candidate.pose = truth.compose(turn);
    candidate.score = 0.5;
    const SceneView view = scene.view();
    const double delta = box_model().priors.delta;
    candidate.verification = verify_object(view.cloud, box_model(), candidate.pose, verification_options(view, delta));
    candidate.removed_points = removed_points(view, box_model(), candidate.pose, delta);
  }
};

TEST(RivalChallenge, ABetterPoseOfTheSameTemplateReplacesTheCandidate) {
  // The control for the tests below: with the competition on, this candidate is replaced. Its
  // one template has no rivals to seed (those are the other templates): the votes decide.
  QuarterTurnScene s;
  s.scene.options.compete.seeds = 0;
  s.scene.options.compete.point_pairs = 1;
  ASSERT_FALSE(s.candidate.removed_points.empty());
  const ReconstructedObject winner = challenge(s.scene.view(), s.candidate);
  EXPECT_LT(test::box_corner_error(winner.pose, s.truth), 0.005);
  EXPECT_GT(winner.verification.quality(), s.candidate.verification.quality());
}

void expect_unchanged(const ReconstructedObject& got, const ReconstructedObject& was) {
  EXPECT_EQ(got.model, was.model);
  EXPECT_EQ(got.pose.matrix(), was.pose.matrix());
  EXPECT_EQ(got.score, was.score);
  EXPECT_EQ(got.removed_points, was.removed_points);
  EXPECT_EQ(got.verification.explained, was.verification.explained);
}

TEST(RivalChallenge, NoSeedsAndNoPointPairsLeaveTheCandidateAsItIs) {
  QuarterTurnScene s;
  s.scene.options.compete.seeds = 0;
  s.scene.options.compete.point_pairs = 0;
  expect_unchanged(challenge(s.scene.view(), s.candidate), s.candidate);
}

TEST(RivalChallenge, ACandidateWithoutPointsIsNotChallenged) {
  QuarterTurnScene s;
  ReconstructedObject empty = s.candidate;
  empty.removed_points.clear();
  expect_unchanged(challenge(s.scene.view(), empty), empty);
}

}  // namespace
}  // namespace infermod
