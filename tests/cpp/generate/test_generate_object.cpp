// Generate end to end (Algorithm 5) and its pieces: annotations, the repetition rule
// (Algorithm 8), articulation at a 90-degree joint (Algorithm 7), interchange picks
// (Algorithm 9), closed meshes along generated curves, determinism, and bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "generate_test_helpers.h"
#include "infermod/base/error.h"
#include "infermod/eval/mesh_quality.h"
#include "infermod/generate/generate_object.h"
#include "infermod/generate/interchange.h"
#include "infermod/generate/repetition.h"
#include "infermod/spatial/kd_tree.h"
#include "test_helpers.h"

namespace infermod {
namespace {

using test::block_annotations;
using test::block_template;
using test::lattice_box;
using test::error_message;
using test::pts;
using test::vertices_where;

/// Coarse settings for the tests (sample spacing 0.06 on the 2 x 1 x 1 block).
GenerateOptions coarse() {
  GenerateOptions o;
  o.sample_spacing = 0.06;
  o.node_spacing = 0.25;
  o.mesh.min_component_volume_fraction = 0.0;  // keep every component: an interior shell would show
  return o;
}

void expect_closed_solid(const Mesh& m, const std::string& what) {
  const MeshTopology t = mesh_topology(m);
  EXPECT_TRUE(t.watertight) << what << ": boundary " << t.boundary_edges << ", non-manifold " << t.nonmanifold_edges;
  EXPECT_EQ(t.components, 1u) << what;
  EXPECT_EQ(count_self_intersections(m), 0u) << what;
}

TEST(GenerateAnnotations, SidecarRoundTripAndErrors) {
  const Annotations a = parse_annotations(R"({"axis": "y", "repeat": [3, 1, 2, 2], "interchange": {"pegs": [[0, 1], [4, 5]]}})");
  EXPECT_EQ(a.axis, 1);
  EXPECT_EQ(a.repeat, (std::vector<std::int32_t>{1, 2, 3}));
  ASSERT_EQ(a.interchange.size(), 1u);
  EXPECT_EQ(a.interchange[0].name, "pegs");
  EXPECT_EQ(a.interchange[0].parts.size(), 2u);
  const Annotations b = parse_annotations(annotations_to_json(a));
  EXPECT_EQ(b.axis, a.axis);
  EXPECT_EQ(b.repeat, a.repeat);
  EXPECT_EQ(b.interchange[0].parts, a.interchange[0].parts);
  EXPECT_EQ(parse_annotations("{}").axis, -1);
  EXPECT_NE(error_message([] { parse_annotations("{"); }).find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_message([] { parse_annotations(R"({"axis": "w"})"); }).find("axis"), std::string::npos);
  EXPECT_NE(error_message([] { parse_annotations(R"({"repeat": [1, -2]})"); }).find("out of range"), std::string::npos);
  EXPECT_NE(error_message([] { parse_annotations(R"({"interchange": {"s": [[1]]}})"); }).find("at least 2"), std::string::npos);
  EXPECT_NE(error_message([] { parse_annotations(R"({"repaet": []})"); }).find("unknown key"), std::string::npos);
  // Found by fuzz/fuzz_annotations: the JSON parser quotes the byte it stopped at, here 0xA2
  // (no UTF-8 on its own); the message shows it escaped, so Python and terminals can show it.
  const std::string bad_byte = error_message([] { parse_annotations("\xa2}"); });
  EXPECT_NE(bad_byte.find("not valid JSON"), std::string::npos) << bad_byte;
  EXPECT_EQ(bad_byte.find('\xa2'), std::string::npos) << bad_byte;
  EXPECT_NE(bad_byte.find("\\xA2"), std::string::npos) << bad_byte;
  // Also found by it: a number beyond double range was nlohmann's out_of_range, not an Error.
  EXPECT_NE(error_message([] { parse_annotations(R"({"repeat": [1e400]})"); }).find("not valid JSON"), std::string::npos);
}

TEST(GenerateAnnotations, ResolveLabelsAndBoundaryEdges) {
  const Mesh m = block_template();
  const Annotations a = block_annotations(m);
  const ResolvedAnnotations r = resolve_annotations(m.vertices, m.faces, a);
  EXPECT_EQ(r.axis, 0);  // longest bounding-box axis
  EXPECT_NEAR(r.repeat_min, 0.5, 1e-6);
  EXPECT_NEAR(r.repeat_max, 1.5, 1e-6);
  PointsD s = pts({{0.1, 0.5, 1.0}, {1.0, 0.5, 1.0}, {1.9, 0.5, 1.0}});
  const SampleLabels l = label_samples(r, s, {0, 0, 0});
  EXPECT_EQ(l.region[0], AxisRegion::Head);
  EXPECT_EQ(l.region[1], AxisRegion::Repeat);
  EXPECT_EQ(l.region[2], AxisRegion::Tail);
  EXPECT_EQ(l.anchor_count, 2);
  const auto marked = mark_boundary_edges(l, {{0, 1}, {0, 2}, {1, 2}});
  EXPECT_EQ(marked, (std::vector<std::uint8_t>{1, 1, 1}));
  EXPECT_EQ(mark_boundary_edges(l, {{0, 0}}), (std::vector<std::uint8_t>{0}));
}

// A part is placed by its rim (where it meets the rest of the template): a raised peg and a
// flat patch of the same footprint get the same height, so a peg put in the flat patch's place
// stands on the top face instead of sinking by half its height.
TEST(GenerateAnnotations, PartsArePlacedByTheirRim) {
  const Mesh m = lattice_box({2, 1, 1}, {8, 4, 4}, [](Eigen::Vector3d p) {
    if (p.z() > 1 - 1e-9 && p.x() > 0.5 + 1e-9 && p.x() < 1.0 - 1e-9 && p.y() > 0.25 + 1e-9 && p.y() < 0.75 - 1e-9)
      p.z() += 0.5;  // the peg: top vertices strictly inside [0.5, 1] x [0.25, 0.75]
    return p;
  });
  auto patch = [&](float x0) {
    return vertices_where(m, [x0](const Eigen::Vector3f& p) {
      return p.z() > 1 - 1e-5f && p.x() >= x0 - 1e-5f && p.x() <= x0 + 0.5f + 1e-5f && p.y() >= 0.25f - 1e-5f &&
             p.y() <= 0.75f + 1e-5f;
    });
  };
  Annotations a;
  a.interchange.push_back({"top", {patch(0.5f), patch(1.25f)}});
  const ResolvedAnnotations r = resolve_annotations(m.vertices, m.faces, a);
  ASSERT_EQ(r.part_centers[0].size(), 2u);
  EXPECT_TRUE(r.part_centers[0][0].isApprox(Eigen::Vector3d(0.75, 0.5, 1.0), 1e-6));
  EXPECT_TRUE(r.part_centers[0][1].isApprox(Eigen::Vector3d(1.5, 0.5, 1.0), 1e-6));
}

TEST(GenerateRepetition, RoundingRuleAndStretch) {
  // a = 1, l = 2, b = 1: n = max(1, floor((L - 2) / 2 + 1/2)).
  struct Case { double L; int n; };
  for (const Case c : {Case{4.0, 1}, Case{4.9, 1}, Case{5.0, 2}, Case{10.0, 4}, Case{10.99, 4}, Case{11.0, 5}}) {
    const RepetitionPlan p = plan_repetition(c.L, 1, 2, 1);
    EXPECT_EQ(p.count, c.n) << "L = " << c.L;
    EXPECT_NEAR(p.stretch * (1 + c.n * 2 + 1), c.L, 1e-12);
  }
  EXPECT_NE(error_message([] { plan_repetition(3.9, 1, 2, 1); }).find("shorter than one template"), std::string::npos);
  const RepetitionPlan none = plan_repetition(8, 4, 0, 0);
  EXPECT_EQ(none.count, 0);
  EXPECT_DOUBLE_EQ(none.stretch, 2.0);
}

TEST(GenerateRepetition, TokenRuleAtTheRegionBoundary) {
  const RepetitionPlan p = plan_repetition(10, 1, 2, 1);  // n = 4
  Token t;
  EXPECT_EQ(repetition_crossing(p, AxisRegion::Head, AxisRegion::Repeat, t), RepetitionMove::Pass);
  EXPECT_EQ(t.repetition, 0);
  t.repetition = 1;
  EXPECT_EQ(repetition_crossing(p, AxisRegion::Repeat, AxisRegion::Tail, t), RepetitionMove::Redirect);
  EXPECT_EQ(t.repetition, 2);
  EXPECT_DOUBLE_EQ(t.offset, 4.0);
  t.repetition = 3;
  EXPECT_EQ(repetition_crossing(p, AxisRegion::Repeat, AxisRegion::Tail, t), RepetitionMove::Pass);
  EXPECT_EQ(t.repetition, -1);
  EXPECT_DOUBLE_EQ(t.offset, 6.0);  // tail after the last copy: (n - 1) l
  t.repetition = 2;
  EXPECT_EQ(repetition_crossing(p, AxisRegion::Repeat, AxisRegion::Head, t), RepetitionMove::Drop);
  t.repetition = 0;
  EXPECT_EQ(repetition_crossing(p, AxisRegion::Repeat, AxisRegion::Head, t), RepetitionMove::Pass);
  EXPECT_DOUBLE_EQ(t.offset, 0.0);
  EXPECT_EQ(repetition_crossing(p, AxisRegion::Head, AxisRegion::Tail, t), RepetitionMove::Drop);
}

// Straight curve of length L, repeat region of length l = 1: the count follows the rule and the
// flared ends of the template appear exactly once, at the two ends.
TEST(GenerateRepetition, StraightCurveCountAndEndAnchorsOnce) {
  // 2 x 1 x 1 block whose ends (x < 0.25, x > 1.75) are flared to 1.6 times the cross-section.
  const Mesh m = lattice_box({2, 1, 1}, {8, 4, 4}, [](Eigen::Vector3d p) {
    if (p.x() < 0.3 || p.x() > 1.7) {
      p.y() = 0.5 + 1.6 * (p.y() - 0.5);
      p.z() = 0.5 + 1.6 * (p.z() - 0.5);
    }
    return p;
  });
  const Annotations a = block_annotations(m);
  for (const double L : {6.2, 6.6}) {
    const Parameterization c = make_parameterization(pts({{0, 0, 0}, {L, 0, 0}}));
    const GenerateResult r = generate_object(m.vertices, m.faces, a, c, coarse());
    const int n = static_cast<int>(std::floor((L - 1.0) / 1.0 + 0.5));
    EXPECT_EQ(r.counts.repetitions, n) << "L = " << L;
    EXPECT_NEAR(r.stretch, L / (1.0 + n), 1e-12);
    EXPECT_EQ(r.counts.removed_samples, 0);  // a straight curve has no joint
    // Flared samples (|y| or |z| beyond the plain cross-section) only within the two end pieces.
    const double s = r.stretch;
    int at_start = 0, at_end = 0, elsewhere = 0;
    for (Eigen::Index i = 0; i < r.samples.rows(); ++i) {
      const double x = r.samples(i, 0);
      if (std::max(std::abs(r.samples(i, 1)), std::abs(r.samples(i, 2))) < 0.62) continue;
      if (x < 0.5 * s) ++at_start;
      else if (x > L - 0.5 * s) ++at_end;
      else ++elsewhere;
    }
    EXPECT_GT(at_start, 20);
    EXPECT_GT(at_end, 20);
    EXPECT_EQ(elsewhere, 0);
    const Eigen::Vector3f lo = r.mesh.vertices.colwise().minCoeff(), hi = r.mesh.vertices.colwise().maxCoeff();
    EXPECT_NEAR(lo.x(), 0.0, 0.1);
    EXPECT_NEAR(hi.x(), L, 0.1);
    expect_closed_solid(r.mesh, "straight");
  }
}

/// Signed distance to the axis-aligned box [lo, hi].
double box_sdf(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = 0.5 * (lo + hi), e = 0.5 * (hi - lo);
  const Eigen::Vector3d q = (p - c).cwiseAbs() - e;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// A 90-degree joint: the curve (0,0,0) -> (6,0,0) -> (6,6,0) carries the 1 x 1 cross-section
// into the L-shaped solid [0, 6.5] x [-0.5, 0.5] u [5.5, 6.5] x [-0.5, 6] (z in [-0.5, 0.5]).
TEST(GenerateArticulation, NinetyDegreeJointHasNoGapAndNoInteriorPoints) {
  const Mesh m = block_template();
  const Parameterization c = make_parameterization(pts({{0, 0, 0}, {6, 0, 0}, {6, 6, 0}}));
  const GenerateOptions o = coarse();
  const GenerateResult r = generate_object(m.vertices, m.faces, block_annotations(m), c, o);
  EXPECT_EQ(r.counts.repetitions, 11);
  EXPECT_GT(r.counts.removed_samples, 0);
  EXPECT_GT(r.counts.filler_samples, 0);
  const Eigen::Vector3d lo1(0, -0.5, -0.5), hi1(6.5, 0.5, 0.5), lo2(5.5, -0.5, -0.5), hi2(6.5, 6, 0.5);
  // The L with its outer corner cut along the chamfer the stretched lines span, from (6, -0.5)
  // to (6.5, 0): the solid the joint should produce.
  auto sdf = [&](const Eigen::Vector3d& p) {
    const double l = std::min(box_sdf(p, lo1, hi1), box_sdf(p, lo2, hi2));
    return std::max(l, ((p.x() - 6.0) - p.y() - 0.5) / std::sqrt(2.0));
  };
  const double h = o.sample_spacing;
  // No leftover interior points: nothing deeper than 1.5 spacings inside the L (the inner side
  // of the bend would leave points up to 0.5 deep).
  double deepest = 0;
  for (Eigen::Index i = 0; i < r.samples.rows(); ++i)
    deepest = std::max(deepest, -sdf(r.samples.row(i).transpose().cast<double>()));
  EXPECT_LT(deepest, 1.5 * h);
  // No gap: the joint's surface (the L's faces within 1 of the corner) is covered within 2.5
  // spacings, and so is the chamfer itself.
  const KdTree tree(r.samples);
  auto covered = [&](const Eigen::Vector3d& p) {
    std::vector<float> d2;
    Indices idx;
    tree.knn(p.cast<float>(), 1, idx, d2);
    return std::sqrt(d2[0]) < 2.5 * h;
  };
  int probes = 0, holes = 0;
  for (double a = -1.0; a <= 1.0; a += 0.05)
    for (double b = -0.5; b <= 0.5; b += 0.05) {
      const std::vector<Eigen::Vector3d> candidates = {
          {6.0 + a, -0.5, b}, {6.0 + a, 0.5, b}, {5.5, 0.5 + a, b}, {6.5, a, b}, {6.0 + a, b, 0.5}, {6.0 + a, b, -0.5},
          {6.0 + b, a, 0.5}, {6.0 + b, a, -0.5}};
      for (const auto& p : candidates) {
        if (std::abs(sdf(p)) > 1e-9) continue;  // not on the surface (or in the cut-off corner)
        ++probes;
        if (!covered(p)) ++holes;
      }
      const double t = (a + 1.0) / 2.0;  // chamfer: (6, -0.5) + t (0.5, 0.5)
      ++probes;
      if (!covered(Eigen::Vector3d(6.0 + 0.5 * t, -0.5 + 0.5 * t, b))) ++holes;
    }
  EXPECT_GT(probes, 500);
  EXPECT_EQ(holes, 0);
  // From the mesh: one closed component (an interior shell would be a second one), and no
  // vertex deep inside the L.
  expect_closed_solid(r.mesh, "90-degree joint");
  double mesh_deepest = 0;
  for (Eigen::Index i = 0; i < r.mesh.vertices.rows(); ++i)
    mesh_deepest = std::max(mesh_deepest, -sdf(r.mesh.vertices.row(i).transpose().cast<double>()));
  EXPECT_LT(mesh_deepest, 3 * h);
}

TEST(GenerateObject, ClosedSolidAlongHilbertTurtleAndBentPolyline) {
  const Mesh m = block_template();
  const Annotations a = block_annotations(m);
  const double step = default_curve_step(m.vertices, a);
  EXPECT_DOUBLE_EQ(step, 3.0);
  const std::vector<std::pair<std::string, PointsD>> curves = {
      {"hilbert order 2", hilbert_curve(2, step, false)},
      {"turtle 12 steps", turtle_walk(12, step, false, 7)},
      {"polyline with 90-degree bends", pts({{0, 0, 0}, {5, 0, 0}, {5, 4, 0}, {9, 4, 0}, {9, 4, 4}})}};
  for (const auto& [name, p] : curves) {
    const Parameterization c = make_parameterization(p);
    GenerateOptions o = coarse();
    o.sample_spacing = 0.08;
    const GenerateResult r = generate_object(m.vertices, m.faces, a, c, o);
    expect_closed_solid(r.mesh, name);
    EXPECT_EQ(r.counts.fitted_patches, r.counts.anchor_nodes + r.counts.repetitions * r.counts.annotated_nodes) << name;
  }
}


TEST(GenerateObject, SameSeedBitIdenticalDifferentSeedsDifferentPicks) {
  const Mesh m = block_template();
  const Annotations a = test::pegged_block_annotations(m);
  const Parameterization c = make_parameterization(pts({{0, 0, 0}, {7, 0, 0}, {7, 5, 0}}));
  GenerateOptions o = coarse();
  o.sample_spacing = 0.08;
  const GenerateResult r1 = generate_object(m.vertices, m.faces, a, c, o);
  const GenerateResult r1b = generate_object(m.vertices, m.faces, a, c, o);
  EXPECT_TRUE(r1.mesh.vertices == r1b.mesh.vertices);
  EXPECT_TRUE(r1.mesh.faces == r1b.mesh.faces);
  ASSERT_EQ(r1.picks.size(), 2u * r1.counts.repetitions);  // two regions per repetition
  o.seed = 2;
  const GenerateResult r2 = generate_object(m.vertices, m.faces, a, c, o);
  ASSERT_EQ(r2.picks.size(), r1.picks.size());
  int differ = 0;
  for (std::size_t i = 0; i < r1.picks.size(); ++i) {
    EXPECT_EQ(r1.picks[i].part, interchange_choice(1, r1.picks[i].set, r1.picks[i].slot, r1.picks[i].repetition, 2));
    differ += r1.picks[i].part != r2.picks[i].part;
  }
  EXPECT_GT(differ, 0);
  expect_closed_solid(r1.mesh, "interchange");
  // Both parts occur in some repetition (over 2 x 12 picks).
  int ones = 0;
  for (const auto& p : r1.picks) ones += p.part;
  EXPECT_GT(ones, 0);
  EXPECT_LT(ones, static_cast<int>(r1.picks.size()));
}

TEST(GenerateObject, BadInputGivesClearErrors) {
  const Mesh m = block_template();
  const Annotations a = block_annotations(m);
  const GenerateOptions o = coarse();
  auto run = [&](const Annotations& ann, const PointsD& p) {
    return error_message([&] { generate_object(m.vertices, m.faces, ann, make_parameterization(p), o); });
  };
  EXPECT_NE(run(a, pts({{0, 0, 0}, {1.5, 0, 0}})).find("shorter than one template"), std::string::npos);
  Annotations missing = a;
  missing.repeat.push_back(static_cast<std::int32_t>(m.vertices.rows()) + 3);
  EXPECT_NE(run(missing, pts({{0, 0, 0}, {8, 0, 0}})).find("names vertex"), std::string::npos);
  Annotations everything;
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) everything.repeat.push_back(static_cast<std::int32_t>(i));
  EXPECT_NE(run(everything, pts({{0, 0, 0}, {8, 0, 0}})).find("no anchor samples"), std::string::npos);
  EXPECT_NE(run(a, pts({{0, 0, 0}, {4, 0, 0}, {4, 0.6, 0}, {8, 0.6, 0}})).find("bends too tightly"), std::string::npos);
  EXPECT_NE(run(a, pts({{0, 0, 0}, {6, 0, 0}, {6, 4, 0}, {3, 4, 0}, {3, 1, 0}})).find("passes within"), std::string::npos);
  EXPECT_NE(error_message([] { make_parameterization(pts({{0, 0, 0}, {0, 0, 0}})); }).find("zero length"), std::string::npos);
  GenerateOptions bad = o;
  bad.support_required = 0;
  EXPECT_NE(error_message([&] { generate_object(m.vertices, m.faces, a, make_parameterization(pts({{0, 0, 0}, {8, 0, 0}})), bad); })
                .find("support_required"), std::string::npos);
}

}  // namespace
}  // namespace infermod
