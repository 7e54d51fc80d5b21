#include <algorithm>
#include <cmath>
#include <random>

#include "infermod/cloud/remove_statistical_outliers.h"
#include "infermod/base/error.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

// The PCL/Open3D rule computed by brute force: mean distance to the k nearest other points,
// threshold mean + ratio * sample standard deviation.
Indices brute_force_inliers(const Points& p, int k, double ratio) {
  const int n = static_cast<int>(p.rows());
  std::vector<double> mean(n);
  for (int i = 0; i < n; ++i) {
    std::vector<double> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.push_back((p.row(i).cast<double>() - p.row(j).cast<double>()).norm());
    std::sort(d.begin(), d.end());
    const int m = std::min<int>(k, static_cast<int>(d.size()));
    double s = 0;
    for (int j = 0; j < m; ++j) s += d[j];
    mean[i] = s / m;
  }
  double avg = 0;
  for (double m : mean) avg += m;
  avg /= n;
  double var = 0;
  for (double m : mean) var += (m - avg) * (m - avg);
  const double threshold = avg + ratio * std::sqrt(var / (n - 1));
  Indices keep;
  for (int i = 0; i < n; ++i)
    if (mean[i] <= threshold) keep.push_back(i);
  return keep;
}

// 5000 points on the unit square of z = 0, then 50 points 5 to 10 units off the plane.
Points plane_with_outliers(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), far(-10.0f, 10.0f), height(5.0f, 10.0f);
  Points p(5050, 3);
  for (int i = 0; i < 5000; ++i) p.row(i) << u(rng), u(rng), 0.0f;
  for (int i = 5000; i < 5050; ++i) p.row(i) << far(rng), far(rng), (rng() & 1u ? 1.0f : -1.0f) * height(rng);
  return p;
}

}  // namespace

TEST(Outlier, PlantedFarPointsAreRemovedAndThePlaneKept) {
  const Indices keep = statistical_inliers(plane_with_outliers(1));
  EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
  const auto kept_plane = std::count_if(keep.begin(), keep.end(), [](int i) { return i < 5000; });
  const auto kept_outliers = std::count_if(keep.begin(), keep.end(), [](int i) { return i >= 5000; });
  EXPECT_GE(kept_plane, 4950);
  EXPECT_EQ(kept_outliers, 0);
}

TEST(Outlier, MatchesTheBruteForceRule) {
  Points p = plane_with_outliers(2).topRows(600);
  // A handful of mild outliers just off the plane, so the threshold really decides.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 20; ++i) p.row(i) << u(rng), u(rng), 0.05f + 0.2f * u(rng);
  for (const double ratio : {0.5, 1.0, 2.0}) {
    const Indices expected = brute_force_inliers(p, 8, ratio);
    EXPECT_LT(expected.size(), 600u);
    EXPECT_EQ(statistical_inliers(p, {8, ratio}), expected) << "std_ratio " << ratio;
  }
}

TEST(Outlier, FewerPointsThanNeighborsUsesAllOthers) {
  Points p(4, 3);
  p << 0, 0, 0, 1, 0, 0, 0, 1, 0, 9, 9, 9;
  EXPECT_EQ(statistical_inliers(p, {16, 0.5}), brute_force_inliers(p, 3, 0.5));
  EXPECT_EQ(statistical_inliers(p, {16, 0.5}), statistical_inliers(p, {3, 0.5}));
  EXPECT_EQ(statistical_inliers(p.topRows(1)), (Indices{0}));
  EXPECT_TRUE(statistical_inliers(Points()).empty());
}

TEST(Outlier, BadParametersThrow) {
  const Points p = plane_with_outliers(4).topRows(100);
  EXPECT_THROW(statistical_inliers(p, {0, 2.0}), Error);
  EXPECT_THROW(statistical_inliers(p, {16, -1.0}), Error);
  EXPECT_THROW(statistical_inliers(p, {16, std::nan("")}), Error);
  try {
    statistical_inliers(p, {0, 2.0});
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "statistical_inliers: k must be >= 1, got 0");
  }
}
