// The search stage's bookkeeping (reconstruct/seed_search.h): the tolerance schedule, seed
// rounds handed out in batches, and the queue of hypotheses that skips repeats of a failure.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "infermod/reconstruct/reconstruct_options.h"
#include "infermod/reconstruct/reconstruct_result.h"
#include "infermod/reconstruct/seed_search.h"

namespace infermod {
namespace {

/// Eight clusters of two points 1 mm apart at the corners of a unit cube: point 2c is corner c,
/// point 2c + 1 its partner. One subdivision puts each cluster in a leaf of its own.
struct ClusterOctree {
  Points positions = Points(16, 3);
  SeedOctree octree;

  static Points corners() {
    Points p(16, 3);
    for (int c = 0; c < 8; ++c) {
      const Eigen::RowVector3f corner(c & 1 ? 1.0f : 0.0f, c & 2 ? 1.0f : 0.0f, c & 4 ? 1.0f : 0.0f);
      p.row(2 * c) = corner;
      p.row(2 * c + 1) = corner + Eigen::RowVector3f(0.001f, 0.0f, 0.0f);
    }
    return p;
  }
  static SeedOctreeOptions one_split() {
    SeedOctreeOptions o;
    o.leaf_size = 0.01;
    o.max_depth = 1;
    return o;
  }
  ClusterOctree() : positions(corners()), octree(positions, one_split()) {}
};

Indices sorted(Indices a) {
  std::sort(a.begin(), a.end());
  return a;
}

TEST(SeedSearch, ToleranceScheduleShrinksByTheStepUntilTheFloor) {
  SearchStageOptions o;
  o.tolerance_step = 0.1;
  o.tolerance_floor = 0.7;
  o.idle_steps = 0;
  const std::vector<Tolerances> start{{0.4, 0.6}, {0.2, 0.3}};
  SeedSearch search(start, o, 1, 2);
  ClusterOctree c;
  ReconstructStats stats;
  EXPECT_EQ(search.factor(), 1.0);
  EXPECT_EQ(search.current()[1].ring, 0.3);
  for (int n = 1; n <= 4; ++n) {
    Hypothesis h;
    h.seed = 0;
    h.model = 0;
    search.queue({{h}}, stats);
    ASSERT_TRUE(search.has_pending());
    search.step(c.octree, stats);
    EXPECT_FALSE(search.has_pending()) << "a step empties the queue";
    const double factor = std::pow(0.9, n);
    EXPECT_NEAR(search.factor(), factor, 1e-12);
    for (std::size_t m = 0; m < start.size(); ++m) {
      EXPECT_NEAR(search.current()[m].root, start[m].root * factor, 1e-12);
      EXPECT_NEAR(search.current()[m].ring, start[m].ring * factor, 1e-12);
    }
    EXPECT_EQ(search.start()[0].root, 0.4);
    EXPECT_EQ(stats.tolerance_steps, n);
    EXPECT_NEAR(stats.final_tolerance_factor, factor, 1e-12);
    EXPECT_EQ(search.exhausted(), factor < 0.7) << n << " steps";  // 0.9, 0.81, 0.729, then 0.656
  }
  EXPECT_TRUE(search.exhausted());
}

TEST(SeedSearch, TheScheduleEndsAfterIdleStepsWithoutAKeptObject) {
  SearchStageOptions o;
  o.tolerance_step = 0.05;
  o.tolerance_floor = 0.5;  // nine steps away
  o.idle_steps = 2;
  SeedSearch search({{0.4, 0.6}}, o, 1, 1);
  ClusterOctree c;
  ReconstructStats stats;
  search.step(c.octree, stats);
  EXPECT_FALSE(search.exhausted()) << "one step without a find of the two allowed";
  search.cloud_changed();  // an object was kept: the count starts again
  search.step(c.octree, stats);
  EXPECT_FALSE(search.exhausted());
  EXPECT_STREQ(search.end_reason(), "");
  search.step(c.octree, stats);
  EXPECT_TRUE(search.exhausted()) << "two steps in a row kept nothing";
  EXPECT_STREQ(search.end_reason(), "a tolerance step found nothing");
  EXPECT_NEAR(search.factor(), std::pow(0.95, 3), 1e-12) << "far above the floor";
}

TEST(SeedSearch, AStepComesWhenMoreThanTheTriedFractionWasTried) {
  SearchStageOptions o;
  o.tried_fraction = 0.5;
  o.seeds_per_batch = 8;
  SeedSearch search({{0.4, 0.6}}, o, 1, 1);
  ClusterOctree c;
  ReconstructStats stats;
  Indices seeds;
  ASSERT_TRUE(search.next_seeds(c.octree, seeds));
  ASSERT_EQ(seeds.size(), 8u);  // half of the 16 points tried: not more than half
  EXPECT_FALSE(search.should_step(c.octree));
  c.octree.mark_tried({seeds.front() ^ 1});
  EXPECT_TRUE(search.should_step(c.octree));
  search.step(c.octree, stats);
  EXPECT_EQ(c.octree.tried_active_count(), 0u) << "every active point is untried again";
  EXPECT_FALSE(search.should_step(c.octree));
}

TEST(SeedSearch, NextSeedsHandsOutEachRoundInBatches) {
  SearchStageOptions o;
  o.seeds_per_batch = 3;
  SeedSearch search({{0.4, 0.6}}, o, 7, 1);
  ClusterOctree c;
  Indices seeds, all;
  for (int round = 0; round < 2; ++round) {
    std::set<std::int32_t> clusters;
    for (const std::size_t expected : {3u, 3u, 2u}) {
      ASSERT_TRUE(search.next_seeds(c.octree, seeds));
      EXPECT_EQ(seeds.size(), expected) << "round " << round;
      for (const std::int32_t i : seeds) clusters.insert(i / 2), all.push_back(i);
    }
    EXPECT_EQ(clusters.size(), 8u) << "one seed per leaf a round";
  }
  EXPECT_FALSE(search.next_seeds(c.octree, seeds)) << "every point was tried";
  Indices every(16);
  for (std::int32_t i = 0; i < 16; ++i) every[static_cast<std::size_t>(i)] = i;
  EXPECT_EQ(sorted(all), every);
}

TEST(SeedSearch, NextSeedsSkipsSeedsRemovedAfterTheirRoundWasDrawn) {
  SearchStageOptions o;
  o.seeds_per_batch = 3;
  SeedSearch search({{0.4, 0.6}}, o, 7, 1);
  ClusterOctree c;
  Indices first;
  ASSERT_TRUE(search.next_seeds(c.octree, first));
  ASSERT_EQ(first.size(), 3u);
  // Every other cluster leaves the scene; the rest of this round was drawn from them.
  Indices gone;
  for (std::int32_t i = 0; i < 16; ++i)
    if (std::none_of(first.begin(), first.end(), [&](std::int32_t s) { return s / 2 == i / 2; })) gone.push_back(i);
  c.octree.remove(gone);
  Indices seeds;
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(search.next_seeds(c.octree, seeds));
    EXPECT_TRUE(seeds.empty());
  }
  // The next round: the first seeds' partners, the only untried points left.
  ASSERT_TRUE(search.next_seeds(c.octree, seeds));
  Indices partners;
  for (const std::int32_t s : first) partners.push_back(s ^ 1);
  EXPECT_EQ(sorted(seeds), sorted(partners));
  EXPECT_FALSE(search.next_seeds(c.octree, seeds));
}

/// A template of which the queue reads only the box and the diameter.
TemplateModel bare_box() {
  TemplateModel m;
  m.box_min = Eigen::Vector3d(0.0, 0.0, 0.0);
  m.box_max = Eigen::Vector3d(0.2, 0.1, 0.1);
  m.diameter = 0.5;
  return m;
}

/// A hypothesis whose posed box middle lies at center, turned by degrees about a fixed axis.
Hypothesis starting_at(std::int32_t seed, std::int32_t model, const Eigen::Vector3d& center, double degrees,
                       double scale = 1.0) {
  Hypothesis h;
  h.seed = seed;
  h.model = model;
  h.scale = scale;
  Similarity& t = h.root_to_cloud;
  t.scale = scale;
  t.rotation = Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3d middle = 0.5 * (bare_box().box_min + bare_box().box_max);
  t.translation = center - scale * (t.rotation * middle);
  return h;
}

std::vector<std::int32_t> seeds_of(const std::vector<Hypothesis>& batch) {
  std::vector<std::int32_t> out;
  for (const auto& h : batch) out.push_back(h.seed);
  return out;
}

TEST(SeedSearch, NextPendingSkipsInactiveSeedsAndRepeatsOfAFailure) {
  SearchStageOptions o;
  o.seeds_per_batch = 3;
  o.repeat_distance_fraction = 0.05;  // of the diameter 0.5: 25 mm
  o.repeat_angle_degrees = 10.0;
  const std::vector<TemplateModel> models{bare_box(), bare_box()};
  SeedSearch search({{0.4, 0.6}, {0.4, 0.6}}, o, 1, models.size());
  ClusterOctree c;
  c.octree.remove({5});
  ReconstructStats stats;
  const Eigen::Vector3d at(0.3, -0.1, 0.2), dir = Eigen::Vector3d(2, -2, 1) / 3.0;
  search.failed(starting_at(0, 0, at, 0.0));
  Hypothesis voted = starting_at(8, 0, at, 0.0);
  voted.voted = true;
  const std::vector<Hypothesis> queued{
      starting_at(2, 0, at + 0.02 * dir, 5.0),  // a repeat
      starting_at(3, 0, at + 0.03 * dir, 0.0),  // beyond the reach
      starting_at(4, 0, at, 12.0),              // turned farther
      starting_at(5, 0, at, 0.0),               // its seed was removed
      starting_at(6, 1, at, 0.0),               // another template
      starting_at(7, 0, at, 0.0, 1.2),          // another scale
      voted,                                    // a voted pose is never a repeat
      starting_at(9, 0, at + 0.01 * dir, 2.0),  // a repeat
  };
  search.queue({{queued.begin(), queued.begin() + 4}, {queued.begin() + 4, queued.end()}}, stats);
  EXPECT_EQ(stats.hypotheses, 8u);
  EXPECT_EQ(seeds_of(search.next_pending(c.octree, models, stats)), (std::vector<std::int32_t>{3, 4, 6}));
  EXPECT_EQ(seeds_of(search.next_pending(c.octree, models, stats)), (std::vector<std::int32_t>{7, 8}));
  EXPECT_FALSE(search.has_pending());
  EXPECT_EQ(stats.repeats, 2u);

  // An object was kept since: the failed start may pass now.
  search.cloud_changed();
  search.queue({{queued[0], queued[7]}}, stats);
  EXPECT_EQ(seeds_of(search.next_pending(c.octree, models, stats)), (std::vector<std::int32_t>{2, 9}));
  EXPECT_EQ(stats.repeats, 2u);

  // requeue_front puts a hypothesis before the others.
  search.queue({{queued[1]}}, stats);
  search.requeue_front(queued[2]);
  EXPECT_EQ(seeds_of(search.next_pending(c.octree, models, stats)), (std::vector<std::int32_t>{4, 3}));
}

TEST(SeedSearch, WithoutARepeatDistanceEveryHypothesisIsTried) {
  SearchStageOptions o;
  o.repeat_distance_fraction = 0.0;
  const std::vector<TemplateModel> models{bare_box()};
  SeedSearch search({{0.4, 0.6}}, o, 1, 1);
  ClusterOctree c;
  ReconstructStats stats;
  const Eigen::Vector3d at(0.3, -0.1, 0.2);
  search.failed(starting_at(0, 0, at, 0.0));
  search.queue({{starting_at(1, 0, at, 0.0)}}, stats);
  EXPECT_EQ(seeds_of(search.next_pending(c.octree, models, stats)), (std::vector<std::int32_t>{1}));
  EXPECT_EQ(stats.repeats, 0u);
}

TEST(SeedSearch, HypothesisOptionsCopyTheSearchStageAndTheTemplatesAlpha) {
  ReconstructOptions o;
  SearchStageOptions& s = o.search;
  s.ring = 1;
  s.min_points = 13;
  s.min_point_fraction = 0.45;
  s.roots_per_seed = 5;
  s.search_alignments = !s.search_alignments;
  s.spin_ratio = 0.35;
  s.spin_steps = 6;
  s.support_distance_fraction = 0.6;
  s.min_support_distance = 0.004;
  s.coarse_support_samples = 55;
  s.min_support = 0.22;
  s.scales = {0.9, 1.1};
  o.templates.analysis.alpha_degrees = 77.0;
  const HypothesisOptions h = hypothesis_options(o);
  EXPECT_EQ(h.alpha_degrees, 77.0);
  EXPECT_EQ(h.ring, 1);
  EXPECT_EQ(h.min_points, 13);
  EXPECT_EQ(h.min_point_fraction, 0.45);
  EXPECT_EQ(h.roots_per_seed, 5);
  EXPECT_EQ(h.search_alignments, s.search_alignments);
  EXPECT_EQ(h.spin_ratio, 0.35);
  EXPECT_EQ(h.spin_steps, 6);
  EXPECT_EQ(h.support_distance_fraction, 0.6);
  EXPECT_EQ(h.min_support_distance, 0.004);
  EXPECT_EQ(h.coarse_support_samples, 55);
  EXPECT_EQ(h.min_support, 0.22);
  EXPECT_EQ(h.scales, (std::vector<double>{0.9, 1.1}));
}

}  // namespace
}  // namespace infermod
