// recognize_structure (Algorithm 3): from a fitted root, the breadth-first walk fits the priors
// where the cloud has matching data, infers them where it has none, and marks those the data
// contradict.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "infermod/recognize/structure_recognition.h"
#include "recognize_test_helpers.h"

namespace infermod {
namespace {

using test::box_model;
using test::kBoxHi;
using test::kBoxLo;

constexpr double kSpacing = 0.002;  // grid cloud: about 120 points per support disc
constexpr int kTop = 5, kSide = 1;  // the faces the cloud shows: +z and +x

/// Distance from p to face f of the test box (a rectangle, not its plane).
double distance_to_face(const Eigen::Vector3d& p, int f) {
  Eigen::Vector3d q = p.cwiseMax(kBoxLo).cwiseMin(kBoxHi);
  q[f / 2] = f % 2 ? kBoxHi[f / 2] : kBoxLo[f / 2];
  return (p - q).norm();
}

/// Whether every face within radius of p is one of faces.
bool only_near(const Eigen::Vector3d& p, double radius, std::initializer_list<int> faces) {
  for (int f = 0; f < 6; ++f)
    if (std::find(faces.begin(), faces.end(), f) == faces.end() && distance_to_face(p, f) <= radius) return false;
  return true;
}

Eigen::Vector3d sample(std::int32_t j) { return box_model().priors.samples.row(j).transpose(); }

/// The prior nearest the middle of face f: its support sphere holds that face alone.
std::int32_t middle_prior(int f) {
  Eigen::Vector3d middle = 0.5 * (kBoxLo + kBoxHi);
  middle[f / 2] = f % 2 ? kBoxHi[f / 2] : kBoxLo[f / 2];
  std::int32_t best = 0;
  for (std::int32_t j = 1; j < box_model().priors.size(); ++j)
    if ((sample(j) - middle).norm() < (sample(best) - middle).norm()) best = j;
  return best;
}

/// Face f replaced by a surface of the same extent and place but a different shape: ridges,
/// a zig-zag of 1.5 mm amplitude and 9 mm period across the face, whose facets are tilted
/// +-34 degrees from it.
test::OrientedPoints ridged_face(int f) {
  test::OrientedPoints g = test::box_face_grid(kBoxLo, kBoxHi, f, kSpacing);
  const int axis = f / 2, u = (axis + 1) % 3;
  const Eigen::Vector3d n = test::box_face_normal(f);
  const double amplitude = 0.0015, period = 0.009;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    const double t = g.positions(i, u) / period - std::floor(g.positions(i, u) / period);  // [0, 1)
    const double tri = t < 0.5 ? 4 * t - 1 : 3 - 4 * t;                                    // -1 .. 1 .. -1
    const double slope = (t < 0.5 ? 4 : -4) * amplitude / period;                          // height change along u
    g.positions.row(i) += amplitude * tri * n.transpose();
    Eigen::Vector3d m = n;
    m[u] -= slope;
    g.normals.row(i) = m.normalized().transpose();
  }
  return g;
}

struct StructureRun {
  test::TestCloud cloud;
  Similarity truth = test::tilted_pose();
  std::int32_t root = middle_prior(kTop);
};

StructureResult run(StructureRun& r, StructureOptions o = {}) {
  const TemplateModel& model = box_model();
  PatchQuery q;
  q.radius = model.priors.delta;
  o.icp.max_distance = 0.2 * model.priors.delta;  // the caller's part (20% of delta)
  o.icp.iterations = 3;
  const double expected = M_PI * q.radius * q.radius / (kSpacing * kSpacing);
  return recognize_structure(r.cloud.view(), model, r.root, r.truth, q, expected, test::default_comparator(), o);
}

/// Largest distance between the box's corners placed by a and by b.
double corner_distance(const Similarity& a, const Similarity& b) {
  double worst = 0.0;
  for (int c = 0; c < 8; ++c)
    worst = std::max(worst, (a.apply(test::box_corner(c)) - b.apply(test::box_corner(c))).norm());
  return worst;
}

/// Of the priors whose support sphere lies on face f alone, how many came out in state st.
std::pair<int, int> on_face_alone(const StructureResult& s, int f, NodeState st) {
  int all = 0, in_state = 0;
  for (std::int32_t j = 0; j < box_model().priors.size(); ++j)
    if (only_near(sample(j), box_model().priors.delta, {f}))
      ++all, in_state += s.state[static_cast<std::size_t>(j)] == st;
  return {in_state, all};
}

TEST(StructureRecognition, SeenFacesAreFittedAndHiddenOnesInferredAtTheTruePose) {
  StructureRun r;
  for (const int f : {kTop, kSide}) r.cloud.add(test::box_face_grid(kBoxLo, kBoxHi, f, kSpacing), r.truth);
  // Walk the whole graph: patches cut off by a hidden face often match badly, and under the
  // default allowance they can stop the walk before it has placed everything.
  StructureOptions o;
  o.max_contradiction_fraction = 1.0;
  const StructureResult s = run(r, o);
  const TemplateModel& model = box_model();
  const double delta = model.priors.delta;
  EXPECT_FALSE(s.failed);
  EXPECT_EQ(s.state[static_cast<std::size_t>(r.root)], NodeState::Fitted);
  int hidden = 0;
  for (std::int32_t j = 0; j < model.priors.size(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    EXPECT_NE(s.state[k], NodeState::Unvisited) << "prior " << j << ": the box's graph is connected";
    if (s.state[k] == NodeState::Fitted) {
      // Refined on exact data from the true pose: ICP has nothing to correct.
      EXPECT_LT(corner_distance(s.transforms[k], r.truth), 0.02 * delta) << "prior " << j;
      EXPECT_LT(rotation_angle_degrees(s.transforms[k].rotation, r.truth.rotation), 0.2) << "prior " << j;
    }
    if (distance_to_face(sample(j), kTop) > delta && distance_to_face(sample(j), kSide) > delta) {
      // No cloud point within its support sphere: placed by the transform carried over from
      // its fitted neighbors, which is the truth.
      ++hidden;
      EXPECT_EQ(s.state[k], NodeState::Inferred) << "prior " << j;
      EXPECT_EQ(s.cloud_points[k], 0) << "prior " << j;
      EXPECT_EQ(s.similarity[k], 0.0) << "prior " << j;
      EXPECT_LT(corner_distance(s.transforms[k], r.truth), 0.02 * delta) << "prior " << j;
      EXPECT_LT(rotation_angle_degrees(s.transforms[k].rotation, r.truth.rotation), 0.2) << "prior " << j;
    }
  }
  EXPECT_GT(hidden, model.priors.size() / 3);
  // Priors whose support lies on one seen face alone see all of their patch, of the right
  // shape. (Along the edges the frames of the patches are less stable, and a patch cut off by
  // a hidden face may match or not.)
  for (const int f : {kTop, kSide}) {
    const auto [fitted, all] = on_face_alone(s, f, NodeState::Fitted);
    EXPECT_GE(fitted, 0.95 * all) << fitted << " of " << all << " on face " << f;
    EXPECT_EQ(on_face_alone(s, f, NodeState::Inferred).first, 0) << "face " << f;
    ASSERT_GT(all, 10) << "face " << f;
  }
  const auto count = [&](NodeState st) { return static_cast<int>(std::count(s.state.begin(), s.state.end(), st)); };
  EXPECT_EQ(s.fitted, count(NodeState::Fitted));
  EXPECT_EQ(s.inferred, count(NodeState::Inferred));
  EXPECT_EQ(s.contradicted, count(NodeState::Contradicted));
  EXPECT_EQ(s.fitted + s.inferred + s.contradicted, model.priors.size());
}

TEST(StructureRecognition, DifferentlyShapedFaceContradictsTheTemplate) {
  // The whole box, true and with its top replaced by ridges, walked from the bottom.
  StructureRun true_box, ridged_box;
  true_box.root = ridged_box.root = middle_prior(0);
  for (int f = 0; f < 6; ++f) {
    true_box.cloud.add(test::box_face_grid(kBoxLo, kBoxHi, f, kSpacing), true_box.truth);
    ridged_box.cloud.add(f == kTop ? ridged_face(f) : test::box_face_grid(kBoxLo, kBoxHi, f, kSpacing),
                         ridged_box.truth);
  }
  const StructureOptions defaults;
  // The true box passes with the default allowance, so its walk covered the whole graph.
  const StructureResult t = run(true_box);
  EXPECT_FALSE(t.failed);
  EXPECT_LE(t.contradicted, defaults.max_contradiction_fraction * (t.fitted + t.contradicted));
  EXPECT_EQ(std::count(t.state.begin(), t.state.end(), NodeState::Unvisited), 0);
  StructureOptions whole;
  whole.max_contradiction_fraction = 1.0;  // walk the whole graph whatever the data say
  const StructureResult s = run(ridged_box, whole);
  EXPECT_FALSE(s.failed);
  // The priors whose support lies on the top alone: matched by the true top, contradicted by
  // the ridged one (all of the data there, of the wrong shape).
  const auto [fitted, top_alone] = on_face_alone(t, kTop, NodeState::Fitted);
  ASSERT_GT(top_alone, 50);
  EXPECT_GE(fitted, 0.95 * top_alone);
  const int contradicted = on_face_alone(s, kTop, NodeState::Contradicted).first;
  EXPECT_GE(contradicted, 0.9 * top_alone) << contradicted << " of " << top_alone;
  // Out of reach of the top nothing changed, so nothing is judged differently.
  for (std::int32_t j = 0; j < box_model().priors.size(); ++j)
    if (distance_to_face(sample(j), kTop) > 2 * box_model().priors.delta)
      EXPECT_EQ(s.state[static_cast<std::size_t>(j)], t.state[static_cast<std::size_t>(j)]) << "prior " << j;

  // With the default allowance the ridged box fails, as its counts say, and the walk stops
  // there: some priors are never reached.
  const StructureResult d = run(ridged_box);
  EXPECT_TRUE(d.failed);
  EXPECT_GT(d.contradicted, defaults.max_contradiction_fraction * (d.fitted + d.contradicted));
  EXPECT_GE(d.fitted + d.contradicted, defaults.min_evidence_nodes);
  EXPECT_GT(std::count(d.state.begin(), d.state.end(), NodeState::Unvisited), 0);
}

}  // namespace
}  // namespace infermod
