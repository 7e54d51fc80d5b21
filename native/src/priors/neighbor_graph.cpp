#include "infermod/priors/neighbor_graph.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

NeighborGraph build_neighbor_graph(const PointsD& samples, const std::vector<CanonicalFrame>& frames, double delta,
                                   int max_ring) {
  INFERMOD_CHECK(static_cast<std::size_t>(samples.rows()) == frames.size(),
                 samples.rows() << " samples but " << frames.size() << " canonical frames");
  INFERMOD_CHECK(std::isfinite(delta) && delta > 0.0, "support radius delta must be > 0, got " << delta);
  INFERMOD_CHECK(max_ring >= 0 && max_ring <= 8, "ring size must be within [0, 8], got " << max_ring);
  NeighborGraph g;
  g.max_ring = max_ring;
  const auto n = static_cast<std::int32_t>(samples.rows());
  std::vector<std::vector<std::int32_t>> adjacent(static_cast<std::size_t>(n));
  if (n > 0) {
    const Points query = samples.cast<float>();
    const KdTree tree(query);
    const double limit_sq = 4.0 * delta * delta;  // spheres of radius delta overlap below 2 delta
    for (std::int32_t i = 0; i < n; ++i) {
      for (const std::int32_t j : tree.radius(query.row(i).transpose(), static_cast<float>(2.0 * delta))) {
        if (j <= i || (samples.row(j) - samples.row(i)).squaredNorm() >= limit_sq) continue;
        g.edge_nodes.push_back({i, j});
      }
    }
    std::sort(g.edge_nodes.begin(), g.edge_nodes.end());
  }
  const auto ne = static_cast<Eigen::Index>(g.edge_nodes.size());
  g.offsets.resize(ne, 3);
  g.canonical_offsets.resize(ne, 3);
  g.relative.resize(static_cast<std::size_t>(ne));
  for (Eigen::Index e = 0; e < ne; ++e) {
    const auto [i, j] = g.edge_nodes[static_cast<std::size_t>(e)];
    adjacent[static_cast<std::size_t>(i)].push_back(j);
    adjacent[static_cast<std::size_t>(j)].push_back(i);
    const Eigen::Vector3d mi = samples.row(i).transpose(), mj = samples.row(j).transpose();
    g.offsets.row(e) = (mj - mi).transpose();
    g.canonical_offsets.row(e) = frames[static_cast<std::size_t>(i)].apply(mj).transpose();
    g.relative[static_cast<std::size_t>(e)] =
        frames[static_cast<std::size_t>(j)].matrix() * frames[static_cast<std::size_t>(i)].matrix().inverse();
  }

  // Rings by breadth-first search to depth max_ring from every node.
  g.ring_offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  std::vector<int> depth(static_cast<std::size_t>(n), -1);
  std::vector<std::int32_t> visited;
  for (std::int32_t root = 0; root < n; ++root) {
    visited.assign(1, root);
    depth[static_cast<std::size_t>(root)] = 0;
    for (std::size_t head = 0; head < visited.size(); ++head) {
      const std::int32_t u = visited[head];
      const int du = depth[static_cast<std::size_t>(u)];
      if (du == max_ring) continue;
      for (const std::int32_t v : adjacent[static_cast<std::size_t>(u)]) {
        if (depth[static_cast<std::size_t>(v)] >= 0) continue;
        depth[static_cast<std::size_t>(v)] = du + 1;
        visited.push_back(v);
      }
    }
    // visited is in BFS order, so nearer rings come first; within a ring, sort by node.
    std::size_t begin = 1;
    while (begin < visited.size()) {
      std::size_t end = begin;
      const int d = depth[static_cast<std::size_t>(visited[begin])];
      while (end < visited.size() && depth[static_cast<std::size_t>(visited[end])] == d) ++end;
      std::sort(visited.begin() + static_cast<std::ptrdiff_t>(begin), visited.begin() + static_cast<std::ptrdiff_t>(end));
      for (std::size_t k = begin; k < end; ++k) {
        g.ring_nodes.push_back(visited[k]);
        g.ring_distance.push_back(static_cast<std::uint8_t>(d));
      }
      begin = end;
    }
    g.ring_offsets[static_cast<std::size_t>(root) + 1] = static_cast<std::int64_t>(g.ring_nodes.size());
    for (const std::int32_t v : visited) depth[static_cast<std::size_t>(v)] = -1;
  }
  return g;
}

int connected_components(const NeighborGraph& g) {
  const std::int32_t n = g.node_count();
  std::vector<std::int32_t> parent(static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = i;
  auto find = [&](std::int32_t x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  int components = n;
  for (const auto& [i, j] : g.edge_nodes) {
    const std::int32_t a = find(i), b = find(j);
    if (a != b) parent[static_cast<std::size_t>(a)] = b, --components;
  }
  return components;
}

}  // namespace infermod
