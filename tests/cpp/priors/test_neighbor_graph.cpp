#include <set>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/priors/analyze_template.h"
#include "infermod/priors/neighbor_graph.h"
#include "priors/template_meshes.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

void check_graph(const TemplatePriors& p) {
  const NeighborGraph& g = p.graph;
  const int n = p.size();
  ASSERT_EQ(g.node_count(), n);
  EXPECT_EQ(connected_components(g), 1);
  // Edges are exactly the overlapping support spheres (brute force).
  std::set<std::pair<int, int>> want;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if ((p.samples.row(i) - p.samples.row(j)).norm() < 2 * p.delta) want.insert({i, j});
  std::set<std::pair<int, int>> got;
  for (const auto& e : g.edge_nodes) got.insert({e[0], e[1]});
  EXPECT_EQ(got, want);
  // Each edge's offset maps node i's frame onto node j's; the offsets are consistent with it.
  std::vector<std::set<int>> adj(static_cast<std::size_t>(n));
  for (int e = 0; e < g.edge_count(); ++e) {
    const auto [i, j] = g.edge_nodes[static_cast<std::size_t>(e)];
    adj[static_cast<std::size_t>(i)].insert(j), adj[static_cast<std::size_t>(j)].insert(i);
    const CanonicalFrame &fi = p.frames[static_cast<std::size_t>(i)], &fj = p.frames[static_cast<std::size_t>(j)];
    const Eigen::Matrix4d mapped = g.relative[static_cast<std::size_t>(e)] * fi.matrix();
    ASSERT_LT((mapped - fj.matrix()).norm(), 1e-9 * fj.matrix().norm()) << "edge " << i << "-" << j;
    const Eigen::Vector3d mi = p.samples.row(i).transpose(), mj = p.samples.row(j).transpose();
    ASSERT_LT((g.offsets.row(e).transpose() - (mj - mi)).norm(), 1e-12);
    ASSERT_LT((g.canonical_offsets.row(e).transpose() - fi.apply(mj)).norm(), 1e-9);
    // Carrying j's position out of i's frame and back (Eq. 3.8 with T_n->c = T_i^-1) gives mu_j.
    ASSERT_LT((fi.unapply(g.canonical_offsets.row(e).transpose()) - mj).norm(), 1e-9 * p.diagonal);
  }
  // Rings: distance 1 = neighbors; distance 2 = neighbors of neighbors that are neither.
  for (int i = 0; i < n; ++i) {
    std::set<int> ring1, ring2, want2;
    for (auto k = g.ring_offsets[static_cast<std::size_t>(i)]; k < g.ring_offsets[static_cast<std::size_t>(i) + 1]; ++k)
      (g.ring_distance[static_cast<std::size_t>(k)] == 1 ? ring1 : ring2).insert(g.ring_nodes[static_cast<std::size_t>(k)]);
    for (int a : adj[static_cast<std::size_t>(i)])
      for (int b : adj[static_cast<std::size_t>(a)])
        if (b != i && !adj[static_cast<std::size_t>(i)].count(b)) want2.insert(b);
    ASSERT_EQ(ring1, adj[static_cast<std::size_t>(i)]) << "node " << i;
    ASSERT_EQ(ring2, want2) << "node " << i;
  }
}

}  // namespace

TEST(NeighborGraph, SphereConnectedOffsetsMapFramesRingsUpToTwo) {
  const auto sphere = test::sphere_mesh(24, 48);
  TemplateAnalysisOptions o;
  o.delta = 0.35;
  o.sample_count = 200;
  o.subsample_count = 40;
  o.occlusion_rays = 16;
  check_graph(analyze_template(sphere.vertices, sphere.faces, o));
}

TEST(NeighborGraph, BunnyConnected) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bunny_lowres.obj");
  const Mesh m = read_mesh(path);
  TemplateAnalysisOptions o;
  o.sample_count = 250;
  o.delta_fraction = 0.08;
  o.subsample_count = 40;
  o.occlusion_rays = 16;
  check_graph(analyze_template(m.vertices, m.faces, o));
}

TEST(NeighborGraph, TwoSeparateSpheresGiveTwoComponents) {
  // The graph only joins overlapping spheres: two far-apart templates stay apart.
  const auto a = test::sphere_mesh(12, 24);
  Points v(2 * a.vertices.rows(), 3);
  v << a.vertices, (a.vertices.rowwise() + Eigen::RowVector3f(10, 0, 0));
  Faces f(2 * a.faces.rows(), 3);
  f << a.faces, (a.faces.array() + static_cast<int>(a.vertices.rows())).matrix();
  TemplateAnalysisOptions o;
  o.delta = 0.5;
  o.sample_count = 100;
  o.subsample_count = 20;
  o.occlusion_rays = 8;
  const TemplatePriors p = analyze_template(v, f, o);
  EXPECT_EQ(connected_components(p.graph), 2);
  EXPECT_THROW(build_neighbor_graph(p.samples, {}, 0.5), Error);
  EXPECT_THROW(build_neighbor_graph(p.samples, p.frames, 0.5, 9), Error);
}
