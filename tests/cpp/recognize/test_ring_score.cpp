// ring_score (Eq. 3.9): a root's alignment is judged by how well the cloud matches the priors
// around it, ring r weighted 0.5^r, over the neighbors that have data.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>

#include "infermod/recognize/ring_score.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;

constexpr double kSpacing = 0.002;  // grid cloud: about 120 points per support disc

/// Graph distance of every prior from root up to r_max (-1 beyond), by breadth-first search
/// over the model's adjacency lists: the rings Eq. 3.9 sums over.
std::vector<int> rings_from(const TemplateModel& model, std::int32_t root, int r_max) {
  std::vector<int> ring(model.adjacency.size(), -1);
  std::deque<std::int32_t> queue{root};
  ring[static_cast<std::size_t>(root)] = 0;
  while (!queue.empty()) {
    const std::int32_t i = queue.front();
    queue.pop_front();
    if (ring[static_cast<std::size_t>(i)] == r_max) continue;
    for (const std::int32_t j : model.adjacency[static_cast<std::size_t>(i)])
      if (ring[static_cast<std::size_t>(j)] < 0) {
        ring[static_cast<std::size_t>(j)] = ring[static_cast<std::size_t>(i)] + 1;
        queue.push_back(j);
      }
  }
  return ring;
}

PatchQuery query_for(const TemplateModel& model) {
  PatchQuery q;
  q.radius = model.priors.delta;
  return q;
}

/// Eq. 3.9 from its parts: each ring neighbor's cloud patch at the aligned position compared
/// with its prior, averaged with weights 0.5^ring over the neighbors whose patch has a
/// signature. Also returns how many had one.
std::pair<double, int> eq_3_9(const CloudView& cloud, const TemplateModel& model, const std::vector<int>& ring,
                              const Similarity& pose, const PatchQuery& q, const SignatureComparator& comparator) {
  double num = 0.0, den = 0.0;
  int with_data = 0;
  for (std::int32_t j = 0; j < model.priors.size(); ++j) {
    const int r = ring[static_cast<std::size_t>(j)];
    if (r < 1) continue;
    const CloudPatch c = construct_cloud_patch(cloud, pose.apply(model.priors.samples.row(j).transpose()),
                                               pose.apply_normal(model.priors.sample_normals.row(j).transpose()),
                                               q.radius, q.alpha_degrees, model.priors.options.omega, q.min_points);
    if (!c.has_signature()) continue;
    ++with_data;
    const double w = std::pow(0.5, r);
    num += w * comparator.compare(model.descriptors.row(j).transpose(), c.signature).similarity;
    den += w;
  }
  return {den > 0.0 ? num / den : 0.0, with_data};
}

int count_within_ring(const std::vector<int>& ring, int lo, int hi) {
  return static_cast<int>(std::count_if(ring.begin(), ring.end(), [&](int r) { return r >= lo && r <= hi; }));
}

TEST(RingScore, TemplateOnItsOwnSurfaceMatchesAllItsNeighbors) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud;
  cloud.add(test::box_faces_grid(test::kAllFaces, kSpacing), pose);
  const CloudView cv = cloud.view();
  const SignatureComparator comparator = test::default_comparator();
  const PatchQuery q = query_for(model);
  const std::int32_t root = model.root_candidates.front();
  for (const int r_max : {1, 2}) {
    const std::vector<int> ring = rings_from(model, root, r_max);
    const RingScore s = ring_score(cv, model, root, pose, r_max, q, comparator);
    EXPECT_EQ(s.nodes, count_within_ring(ring, 1, r_max)) << "r_max " << r_max;
    if (r_max == 1) EXPECT_EQ(s.nodes, static_cast<int>(model.adjacency[static_cast<std::size_t>(root)].size()));
    // The whole surface was sampled, so every neighbor has a patch to compare.
    EXPECT_EQ(s.nodes_with_data, s.nodes) << "r_max " << r_max;
    const auto [expected, with_data] = eq_3_9(cv, model, ring, pose, q, comparator);
    EXPECT_EQ(with_data, s.nodes_with_data);
    EXPECT_NEAR(s.score, expected, 1e-12) << "r_max " << r_max;
  }
}

TEST(RingScore, NeighborsWithoutDataAreLeftOutOfBothSums) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud;
  cloud.add(test::box_faces_grid(test::kAllFaces, kSpacing), pose);
  const std::int32_t root = model.root_candidates.front();
  const PatchQuery q = query_for(model);
  // Every point within the support radius of a first-ring neighbor leaves the cloud, so those
  // neighbors see nothing.
  for (const std::int32_t j : model.adjacency[static_cast<std::size_t>(root)]) {
    const Eigen::Vector3f c = pose.apply(model.priors.samples.row(j).transpose()).cast<float>();
    for (std::int32_t i = 0; i < cloud.size(); ++i)
      if ((cloud.positions().row(i).transpose() - c).norm() <= q.radius) cloud.deactivate(i);
  }
  const CloudView cv = cloud.view();
  const SignatureComparator comparator = test::default_comparator();

  const RingScore one = ring_score(cv, model, root, pose, 1, q, comparator);
  EXPECT_EQ(one.nodes, static_cast<int>(model.adjacency[static_cast<std::size_t>(root)].size()));
  EXPECT_EQ(one.nodes_with_data, 0);
  EXPECT_EQ(one.score, 0.0);

  const std::vector<int> ring = rings_from(model, root, 2);
  const RingScore two = ring_score(cv, model, root, pose, 2, q, comparator);
  EXPECT_EQ(two.nodes, count_within_ring(ring, 1, 2));
  const auto [expected, with_data] = eq_3_9(cv, model, ring, pose, q, comparator);
  ASSERT_GT(with_data, 0) << "no second-ring neighbor kept enough points";
  EXPECT_LE(with_data, count_within_ring(ring, 2, 2));
  EXPECT_EQ(two.nodes_with_data, with_data);
  EXPECT_NEAR(two.score, expected, 1e-12);
  // Counted as dissimilar, the blind first ring (weight 0.5 each) would have diluted the
  // average to this.
  const double diluted = expected * (0.25 * with_data) / (0.25 * with_data + 0.5 * one.nodes);
  EXPECT_GT(two.score, 1.2 * diluted);
}

TEST(RingScore, RingZeroComparesNoNeighbors) {
  const TemplateModel& model = box_model();
  test::TestCloud cloud;
  cloud.add(test::box_faces_grid(test::kAllFaces, kSpacing));
  const RingScore s = ring_score(cloud.view(), model, model.root_candidates.front(), Similarity{}, 0, query_for(model),
                                 test::default_comparator());
  EXPECT_EQ(s.nodes, 0);
  EXPECT_EQ(s.nodes_with_data, 0);
}

TEST(RingScore, WrongAlignmentsScoreLowerTheWorseTheyAre) {
  const TemplateModel& model = box_model();
  const Similarity pose = test::tilted_pose();
  test::TestCloud cloud;
  cloud.add(test::box_faces_grid(test::kAllFaces, kSpacing), pose);
  const CloudView cv = cloud.view();
  const SignatureComparator comparator = test::default_comparator();
  const PatchQuery q = query_for(model);
  const std::int32_t root = model.root_candidates.front();
  // The same root position turned about an axis in its tangent plane or about its normal, or
  // slid along the surface: the neighbors land off the surface or on differently shaped parts
  // of it, more so the larger the error.
  const Eigen::Vector3d mu = model.priors.samples.row(root).transpose();
  const Eigen::Vector3d n = model.priors.sample_normals.row(root).transpose();
  const Eigen::Vector3d tangent = n.unitOrthogonal();
  const auto turned = [&](double degrees, const Eigen::Vector3d& axis) {
    Similarity t;
    t.rotation = Eigen::AngleAxisd(degrees * M_PI / 180.0, axis).toRotationMatrix();
    t.translation = mu - t.rotation * mu;
    return ring_score(cv, model, root, pose.compose(t), 2, q, comparator).score;
  };
  Similarity slide;
  slide.translation = model.priors.delta * tangent;
  const double right = ring_score(cv, model, root, pose, 2, q, comparator).score;
  const double tilted_20 = turned(20.0, tangent), tilted_45 = turned(45.0, tangent);
  EXPECT_LT(tilted_20, right);
  EXPECT_LT(tilted_45, tilted_20);
  EXPECT_LT(tilted_45, 0.5 * right);
  EXPECT_LT(turned(45.0, n), 0.5 * right);
  EXPECT_LT(ring_score(cv, model, root, pose.compose(slide), 2, q, comparator).score, 0.5 * right);
}

}  // namespace
}  // namespace infermod
