// search_hypotheses (Algorithm 2 at one seed): root matching of every template's priors at
// the seed's cloud patch, alignment, and ring matching.
#include <gtest/gtest.h>

#include <cmath>

#include "infermod/recognize/hypothesis_search.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

constexpr double kSpacing = 0.002;  // grid cloud: about 120 points per support disc of the box

struct SearchScene {
  test::TestCloud cloud;
  Similarity truth = test::tilted_pose();
  std::int32_t seed = -1;
};

/// The box's whole surface at the tilted pose, and as the seed the cloud point nearest where
/// the pose puts the template's first root candidate (near a corner, where one patch pins
/// the pose down up to the box's own symmetries).
SearchScene box_scene() {
  SearchScene s;
  s.cloud.add(test::box_faces_grid(test::kAllFaces, kSpacing), s.truth);
  const std::int32_t root = box_model().root_candidates.front();
  const Eigen::Vector3f spot = s.truth.apply(box_model().priors.samples.row(root).transpose()).cast<float>();
  double best = INFINITY;
  for (std::int32_t i = 0; i < s.cloud.size(); ++i) {
    const double d = (s.cloud.positions().row(i).transpose() - spot).norm();
    if (d < best) best = d, s.seed = i;
  }
  return s;
}

/// A fully seen patch of radius delta on the grid holds about pi delta^2 / spacing^2 points.
double expected_points(const TemplateModel& model) {
  return M_PI * model.priors.delta * model.priors.delta / (kSpacing * kSpacing);
}

HypothesisOptions options() {
  HypothesisOptions o;
  o.min_support_distance = kSpacing;
  return o;
}

TEST(HypothesisSearch, FindsTheTemplateAtItsOwnPose) {
  SearchScene s = box_scene();
  const std::vector<TemplateModel> models{box_model()};
  const auto hs = search_hypotheses(s.cloud.view(), models, {{1e-6, 1e-6}}, s.seed, {expected_points(box_model())},
                                    test::default_comparator(), options());
  ASSERT_FALSE(hs.empty());
  const Hypothesis& h = hs.front();
  EXPECT_EQ(h.seed, s.seed);
  EXPECT_EQ(h.model, 0);
  EXPECT_DOUBLE_EQ(h.scale, 1.0);
  // Eq. 3.7 can only scale the similarity down from the root's weights.
  const TemplatePriors& p = box_model().priors;
  EXPECT_LE(h.root_score, p.feature_weights[h.root] * p.occlusion_weights[h.root] + 1e-12);
  EXPECT_GT(h.root_score, 0.0);
  EXPECT_GE(h.support, options().min_support);
  // Every corner of the aligned box lands near a corner of the true one (a box matches itself
  // under its symmetries too). One patch's frame places it roughly (ICP refines it later):
  // within the 10% of the diameter that calibration counts as a correct match.
  EXPECT_LT(test::box_corner_error(h.root_to_cloud, s.truth), 0.1 * box_model().diameter);
}

TEST(HypothesisSearch, RightTemplateComesFirst) {
  SearchScene s = box_scene();
  // A can, the wrong template, first in the list, so the order cannot come from the list.
  const std::vector<TemplateModel> models{test::coarse_can_model(), box_model()};
  const auto hs = search_hypotheses(s.cloud.view(), models, {{1e-6, 1e-6}, {1e-6, 1e-6}}, s.seed,
                                    {expected_points(test::coarse_can_model()), expected_points(box_model())},
                                    test::default_comparator(), options());
  ASSERT_FALSE(hs.empty());
  EXPECT_EQ(hs.front().model, 1);
  for (std::size_t k = 1; k < hs.size(); ++k) EXPECT_LE(hs[k].root_score, hs.front().root_score);
}

TEST(HypothesisSearch, ToleranceAboveEveryScoreGivesNothing) {
  SearchScene s = box_scene();
  const std::vector<TemplateModel> models{box_model()};
  const auto search = [&](Tolerances t) {
    return search_hypotheses(s.cloud.view(), models, {t}, s.seed, {expected_points(box_model())},
                             test::default_comparator(), options());
  };
  ASSERT_FALSE(search({1e-6, 1e-6}).empty());
  // Root scores are weights times a similarity, ring scores averages of similarities: both at most 1.
  EXPECT_TRUE(search({1.01, 1e-6}).empty());
  EXPECT_TRUE(search({1e-6, 1.01}).empty());
}

TEST(HypothesisSearch, RingZeroLetsTheRootDecide) {
  SearchScene s = box_scene();
  const std::vector<TemplateModel> models{box_model()};
  HypothesisOptions o = options();
  o.ring = 0;
  // With no ring test a ring tolerance no score could reach does not matter.
  const auto hs = search_hypotheses(s.cloud.view(), models, {{1e-6, 1.01}}, s.seed, {expected_points(box_model())},
                                    test::default_comparator(), o);
  ASSERT_FALSE(hs.empty());
  EXPECT_EQ(hs.front().ring_score, hs.front().root_score);
}

TEST(HypothesisSearch, MostlyHiddenSeedPatchGivesNothing) {
  SearchScene s = box_scene();
  // Nine points in ten gone (the seed kept): its patch holds about 12 points, under
  // min_point_fraction (0.3) of what a fully seen patch holds (capped at the 100 sub-samples).
  for (std::int32_t i = 0; i < s.cloud.size(); ++i)
    if (i % 10 != s.seed % 10) s.cloud.deactivate(i);
  const std::vector<TemplateModel> models{box_model()};
  const auto hs = search_hypotheses(s.cloud.view(), models, {{1e-6, 1e-6}}, s.seed, {expected_points(box_model())},
                                    test::default_comparator(), options());
  EXPECT_TRUE(hs.empty());
}

}  // namespace
}  // namespace infermod
