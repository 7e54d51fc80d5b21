// Tests calibrate_tolerances (native/src/reconstruct/tolerance_calibration.cpp), with default options only.
#include <gtest/gtest.h>

#include "infermod/reconstruct/reconstruct_options.h"
#include "recognize/recognize_test_helpers.h"

namespace infermod {
namespace {

// A scene with a point every 2 mm. Calibration thins the template's scan to the density
// recognition works at, so above that only the order of magnitude matters.
constexpr double kDensity = 1.0 / (0.002 * 0.002);

TEST(ToleranceCalibration, TemplateGetsTolerancesFromItsCorrectMatches) {
  std::vector<TemplateModel> models{test::coarse_can_model()};
  ASSERT_EQ(models[0].tol_root, 0.0);
  calibrate_tolerances(models, kDensity, ReconstructOptions{});
  const TemplateModel& m = models[0];
  EXPECT_GT(m.calibration_seeds, 0);
  EXPECT_LE(m.calibration_matches, m.calibration_seeds);
  // A can's rims pin an alignment down up to its spin about the axis (which the correctness
  // test allows: the posed can lies on itself): enough correct matches for medians.
  ASSERT_GE(m.calibration_matches, 5);
  EXPECT_GT(m.tol_root, 0.0);
  EXPECT_GT(m.tol_ring, 0.0);
  EXPECT_LE(m.tol_ring, 1.0);
  // A root score is the root's w_feat * w_occl times a similarity of at most 1: their median
  // cannot exceed the largest weight.
  const Eigen::VectorXd w = m.priors.feature_weights.cwiseProduct(m.priors.occlusion_weights);
  EXPECT_LE(m.tol_root, w.maxCoeff());
  // The node test's threshold is a quantile of similarities, its skew limit one of squared
  // moment differences.
  EXPECT_GE(m.tol_node, 0.0);
  EXPECT_LE(m.tol_node, 1.0);
  EXPECT_GE(m.max_skew, 0.0);
}

TEST(ToleranceCalibration, ScanTooSparseToDescribeAPatchFallsBackToAcceptingAnyRoot) {
  // One point per support disc on average: no seed patch reaches the 8 points a signature
  // needs, so no match can be found, correct or not.
  const double delta = test::box_model().priors.delta;
  std::vector<TemplateModel> models{test::box_model()};
  calibrate_tolerances(models, 1.0 / (M_PI * delta * delta), ReconstructOptions{});
  const TemplateModel& m = models[0];
  EXPECT_GT(m.calibration_seeds, 0);
  EXPECT_EQ(m.calibration_matches, 0);
  EXPECT_EQ(m.tol_root, 1e-3);
  EXPECT_EQ(m.tol_ring, 1e-3);
}

TEST(ToleranceCalibration, TolerancesAlreadySetAreLeftAlone) {
  std::vector<TemplateModel> models{test::box_model()};
  models[0].tol_root = 0.2;
  models[0].tol_ring = 0.3;
  calibrate_tolerances(models, kDensity, ReconstructOptions{});
  EXPECT_EQ(models[0].tol_root, 0.2);
  EXPECT_EQ(models[0].tol_ring, 0.3);
  // Not scanned at all.
  EXPECT_EQ(models[0].calibration_seeds, 0);
  EXPECT_EQ(models[0].tol_node, 0.0);
}

}  // namespace
}  // namespace infermod
