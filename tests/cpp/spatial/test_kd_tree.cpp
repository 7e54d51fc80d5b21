#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

Points random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << u(rng), u(rng), u(rng);
  return p;
}

// (squared distance in double, index) of every point, nearest first.
std::vector<std::pair<double, int>> by_distance(const Points& p, const Eigen::Vector3f& q) {
  std::vector<std::pair<double, int>> d;
  for (int i = 0; i < p.rows(); ++i) d.emplace_back((p.row(i).transpose().cast<double>() - q.cast<double>()).squaredNorm(), i);
  std::sort(d.begin(), d.end());
  return d;
}

}  // namespace

TEST(KdTree, KnnMatchesBruteForce) {
  const Points p = random_points(2000, 7);
  const KdTree tree(p);
  ASSERT_EQ(tree.size(), 2000u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  int checked = 0;
  for (int q = 0; q < 300; ++q) {
    // Half the queries are data points (they must find themselves), half are free positions.
    const Eigen::Vector3f query = q % 2 ? Eigen::Vector3f(p.row(q).transpose()) : Eigen::Vector3f(u(rng), u(rng), u(rng));
    const int k = 1 + q % 20;
    const auto truth = by_distance(p, query);
    // Skip queries whose k-th and (k+1)-th neighbors are too close to tell apart in float.
    if (truth[k].first - truth[k - 1].first < 1e-5 * truth[k].first) continue;
    Indices got;
    std::vector<float> squared;
    tree.knn(query, k, got, squared);
    ASSERT_EQ(got.size(), static_cast<std::size_t>(k));
    ASSERT_EQ(squared.size(), static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) {
      EXPECT_EQ(got[j], truth[j].second) << "query " << q << " rank " << j;
      EXPECT_NEAR(squared[j], truth[j].first, 1e-5);
    }
    if (q % 2) EXPECT_EQ(got[0], q);
    EXPECT_EQ(tree.knn(query, k), got);
    ++checked;
  }
  EXPECT_GT(checked, 280);
}

TEST(KdTree, RadiusMatchesBruteForce) {
  const Points p = random_points(2000, 11);
  const KdTree tree(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int checked = 0;
  std::size_t total = 0;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    const float r = 0.05f + 0.1f * u(rng);
    const auto truth = by_distance(p, query);
    const double r2 = double(r) * r;
    bool ambiguous = false;
    Indices expected;
    for (const auto& [d, i] : truth) {
      if (std::abs(d - r2) < 1e-6) ambiguous = true;
      if (d <= r2) expected.push_back(i);
    }
    if (ambiguous) continue;
    EXPECT_EQ(tree.radius(query, r), expected) << "query " << q;
    // The unordered query finds the same set.
    Indices unordered{-1};  // whatever the buffer held is replaced
    tree.radius_unordered(query, r, unordered);
    std::sort(unordered.begin(), unordered.end());
    Indices sorted_expected = expected;
    std::sort(sorted_expected.begin(), sorted_expected.end());
    EXPECT_EQ(unordered, sorted_expected) << "query " << q;
    total += expected.size();
    ++checked;
  }
  EXPECT_GT(checked, 190);
  EXPECT_GT(total, 1000u);  // the radii are large enough to return real work
}

TEST(KdTree, RadiusIsInclusiveAndZeroFindsExactPoint) {
  Points p(3, 3);
  p << 0, 0, 0, 1, 0, 0, 3, 0, 0;
  const KdTree tree(p);
  EXPECT_EQ(tree.radius(Eigen::Vector3f(0, 0, 0), 1.0f), (Indices{0, 1}));
  EXPECT_EQ(tree.radius(Eigen::Vector3f(3, 0, 0), 0.0f), (Indices{2}));
  EXPECT_TRUE(tree.radius(Eigen::Vector3f(10, 0, 0), 1.0f).empty());
  EXPECT_THROW(tree.radius(Eigen::Vector3f(0, 0, 0), -1.0f), Error);
  Indices out;
  tree.radius_unordered(Eigen::Vector3f(1, 0, 0), 0.0f, out);
  EXPECT_EQ(out, (Indices{1}));
  EXPECT_THROW(tree.radius_unordered(Eigen::Vector3f(0, 0, 0), -1.0f, out), Error);
}

TEST(KdTree, KnnAllRowsStartWithSelfAndMatchSingleQueries) {
  const Points p = random_points(2000, 13);
  const KdTree tree(p);
  const NeighborIndices all = tree.knn_all(8);
  ASSERT_EQ(all.rows(), 2000);
  ASSERT_EQ(all.cols(), 8);
  for (int i = 0; i < all.rows(); ++i) {
    EXPECT_EQ(all(i, 0), i);
    const Indices single = tree.knn(p.row(i).transpose(), 8);
    for (int j = 0; j < 8; ++j) EXPECT_EQ(all(i, j), single[j]) << "row " << i;
  }
}

TEST(KdTree, KnnAllPutsSelfFirstAmongDuplicates) {
  // Five copies of one point and k = 3: a copy need not be among the 3 hits the tree returns
  // for its own position, yet every row must start with the point itself.
  Points p(7, 3);
  p << 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 5, 5, 5;
  const NeighborIndices all = KdTree(p).knn_all(3);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(all(i, 0), i);
  for (int i = 0; i < 5; ++i)
    for (int j = 1; j < 3; ++j) EXPECT_LT(all(i, j), 5) << "row " << i << " must list other copies";
}

TEST(KdTree, KLargerThanSizeIsClamped) {
  const Points p = random_points(5, 17);
  const KdTree tree(p);
  EXPECT_EQ(tree.knn(Eigen::Vector3f(0.5f, 0.5f, 0.5f), 10).size(), 5u);
  const NeighborIndices all = tree.knn_all(10);
  EXPECT_EQ(all.cols(), 5);
  for (int i = 0; i < 5; ++i) {
    Indices row(all.row(i).data(), all.row(i).data() + 5);
    std::sort(row.begin(), row.end());
    EXPECT_EQ(row, (Indices{0, 1, 2, 3, 4}));
  }
}

TEST(KdTree, BadArgumentsThrowAndMoveKeepsTheTree) {
  EXPECT_THROW(KdTree{Points()}, Error);
  const Points p = random_points(10, 19);
  KdTree a(p);
  EXPECT_THROW(a.knn_all(0), Error);
  EXPECT_THROW(a.knn(Eigen::Vector3f::Zero(), 0), Error);
  KdTree b(std::move(a));
  EXPECT_EQ(b.size(), 10u);
  EXPECT_EQ(b.knn(p.row(4).transpose(), 1), (Indices{4}));
}

TEST(KdTree, CappedRadiusIsTheNearestWithinTheRadius) {
  const Points p = random_points(3000, 11);
  const KdTree tree(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int capped = 0, uncapped = 0;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    const float radius = 0.05f + 0.1f * u(rng);
    const int cap = 1 + q % 60;
    // Brute force in float, as the tree measures: the points within the radius, nearest first,
    // ties by index, cut at the cap.
    std::vector<std::pair<float, int>> within;
    for (int i = 0; i < p.rows(); ++i) {
      const float d2 = (p.row(i).transpose() - query).squaredNorm();
      if (d2 <= radius * radius) within.emplace_back(d2, i);
    }
    std::sort(within.begin(), within.end());
    const std::size_t expected = std::min<std::size_t>(within.size(), static_cast<std::size_t>(cap));
    const Indices got = tree.radius(query, radius, cap);
    ASSERT_EQ(got.size(), expected) << "query " << q;
    for (std::size_t j = 0; j < expected; ++j) ASSERT_EQ(got[j], within[j].second) << "query " << q << " rank " << j;
    // Under the cap it is exactly the uncapped list, order included.
    if (within.size() <= static_cast<std::size_t>(cap)) {
      EXPECT_EQ(got, tree.radius(query, radius));
      ++uncapped;
    } else {
      ++capped;
    }
  }
  EXPECT_GT(capped, 40);  // both branches exercised (49 and 151 with these seeds)
  EXPECT_GT(uncapped, 40);
  EXPECT_THROW(tree.radius(Eigen::Vector3f::Zero(), 0.1f, 0), Error);
}

TEST(KdTree, CappedRadiusKeepsTheLowestIndicesAmongEquallyDistantPoints) {
  // 40 copies of one point at the query's distance 0.5, two nearer ones: a cap of 10 keeps the
  // two nearer, then the 8 lowest-numbered copies, whatever the tree's layout.
  Points p(42, 3);
  for (int i = 0; i < 40; ++i) p.row(i) << 0.5f, 0.0f, 0.0f;
  p.row(40) << 0.1f, 0.0f, 0.0f;
  p.row(41) << 0.0f, 0.2f, 0.0f;
  const KdTree tree(p);
  const Indices got = tree.radius(Eigen::Vector3f::Zero(), 1.0f, 10);
  const Indices expected{40, 41, 0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(got, expected);
}
