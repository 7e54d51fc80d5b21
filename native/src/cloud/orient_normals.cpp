#include "infermod/cloud/orient_normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "cloud/detail/check_positions.h"
#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/spatial/spatial_order.h"

namespace infermod {

Points orient_normals_towards(const Points& positions, const Points& normals, const Eigen::Vector3f& viewpoint) {
  detail::check_normals_match(positions, normals, "orient_normals_towards");
  INFERMOD_CHECK(viewpoint.allFinite(), "orient_normals_towards: viewpoint must be finite, got ("
                                            << viewpoint.x() << ", " << viewpoint.y() << ", " << viewpoint.z() << ")");
  Points out = normals;
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, out.rows(), 4096), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3f to_viewer = viewpoint - positions.row(i).transpose();
      if (out.row(i).dot(to_viewer.transpose()) < 0.0f) out.row(i) *= -1.0f;
    }
  });
  return out;
}

Points orient_normals_like(const Points& positions, const Points& normals, const Points& oriented, int k) {
  detail::check_normals_match(positions, normals, "orient_normals_like");
  detail::check_normals_match(positions, oriented, "orient_normals_like");
  INFERMOD_CHECK(k >= 1, "orient_normals_like: k must be >= 1, got " << k);
  Points out = normals;
  if (positions.rows() == 0) return out;
  const KdTree tree(positions);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, out.rows(), 1024), [&](const tbb::blocked_range<Eigen::Index>& r) {
    Indices nn;
    std::vector<float> d2;
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
      tree.knn(positions.row(i).transpose(), k, nn, d2);
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (const std::int32_t j : nn) sum += oriented.row(j).transpose();
      if (out.row(i).dot(sum.transpose()) < 0.0f) out.row(i) *= -1.0f;
    }
  });
  return out;
}

namespace {

const char* const kStage = "orienting normals";
constexpr Eigen::Index kChunk = 65536;

// Neighbor lists without the point itself: row i holds the k nearest other points of i.
// positions are already in spatial order, so consecutive queries stay in cache.
NeighborIndices neighbor_graph(const Points& positions, int k, Progress& progress) {
  const KdTree tree(positions);
  const Eigen::Index n = positions.rows();
  const Eigen::Index kk = std::min<Eigen::Index>(k, n - 1);
  NeighborIndices graph(n, kk);
  for (Eigen::Index begin = 0; begin < n; begin += kChunk) {
    progress.step(0.4 * static_cast<double>(begin) / static_cast<double>(n), kStage);
    const Eigen::Index end = std::min(begin + kChunk, n);
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(begin, end, 512), [&](const tbb::blocked_range<Eigen::Index>& r) {
      Indices found;
      std::vector<float> squared;
      for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
        tree.knn(positions.row(i).transpose(), static_cast<int>(kk + 1), found, squared);
        // Drop i itself; with coincident twins i may be missing, then the farthest goes.
        Eigen::Index col = 0;
        for (const std::int32_t j : found)
          if (j != i && col < kk) graph(i, col++) = j;
      }
    });
  }
  return graph;
}

Points rows_in_order(const Points& rows, const Indices& order) {
  Points out(rows.rows(), 3);
  for (std::size_t s = 0; s < order.size(); ++s) out.row(static_cast<Eigen::Index>(s)) = rows.row(order[s]);
  return out;
}

// An undirected edge a-b of the kNN graph. key packs the weight 1 - |n_a . n_b| (high half)
// and the squared length (low half): for non-negative floats the bit patterns order like the
// values, so one integer comparison orders by weight, then length.
struct Edge {
  std::uint64_t key;
  std::uint32_t a;
  std::uint32_t b;
};

std::uint64_t edge_key(float weight, float squared_length) {
  std::uint32_t w, d;
  std::memcpy(&w, &weight, sizeof w);
  std::memcpy(&d, &squared_length, sizeof d);
  return (static_cast<std::uint64_t>(w) << 32) | d;
}

// Strict total order, so any sorting algorithm and thread count yield the same sequence. On
// flat regions many float weights are equal; preferring the shorter edge then propagates
// through the nearest neighbors rather than by index accident.
struct EdgeBefore {
  bool operator()(const Edge& x, const Edge& y) const {
    if (x.key != y.key) return x.key < y.key;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  }
};

bool lists(const NeighborIndices& graph, Eigen::Index row, std::int32_t j) {
  for (Eigen::Index c = 0; c < graph.cols(); ++c)
    if (graph(row, c) == j) return true;
  return false;
}

// Each undirected edge of the symmetrized kNN graph once: i->j is kept when i < j, or when
// j does not list i (then no j->i will produce it).
bool owns_edge(const NeighborIndices& graph, Eigen::Index i, std::int32_t j) {
  return i < j || !lists(graph, j, static_cast<std::int32_t>(i));
}

std::vector<Edge> weighted_edges(const Points& positions, const Points& normals, const NeighborIndices& graph) {
  const Eigen::Index n = graph.rows();
  // Two passes (count, then fill at prefix offsets) keep the edge order independent of threads.
  std::vector<std::size_t> offset(static_cast<std::size_t>(n) + 1, 0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 4096), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
      std::size_t count = 0;
      for (Eigen::Index c = 0; c < graph.cols(); ++c) count += owns_edge(graph, i, graph(i, c)) ? 1 : 0;
      offset[static_cast<std::size_t>(i) + 1] = count;
    }
  });
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  std::vector<Edge> edges(offset.back());
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 4096), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index i = r.begin(); i != r.end(); ++i) {
      std::size_t at = offset[static_cast<std::size_t>(i)];
      for (Eigen::Index c = 0; c < graph.cols(); ++c) {
        const std::int32_t j = graph(i, c);
        if (!owns_edge(graph, i, j)) continue;
        const float agreement = std::min(1.0f, std::abs(normals.row(i).dot(normals.row(j))));
        const float squared = (positions.row(i) - positions.row(j)).squaredNorm();
        edges[at++] = Edge{edge_key(1.0f - agreement, squared), static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)};
      }
    }
  });
  return edges;
}

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];  // path halving
      x = parent_[x];
    }
    return x;
  }
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> size_;
};

// Minimum spanning forest by Kruskal; also leaves the connected components in sets.
std::vector<Edge> spanning_forest(std::vector<Edge>& edges, DisjointSets& sets, Progress& progress) {
  tbb::parallel_sort(edges.begin(), edges.end(), EdgeBefore());
  std::vector<Edge> tree;
  constexpr std::size_t kEdgeChunk = 1u << 20;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (e % kEdgeChunk == 0)
      progress.step(0.6 + 0.3 * static_cast<double>(e) / static_cast<double>(edges.size()), kStage);
    if (sets.unite(edges[e].a, edges[e].b)) tree.push_back(edges[e]);
  }
  return tree;
}

// Compressed adjacency of the forest: the neighbors of v are target[start[v] .. start[v+1]).
struct Adjacency {
  std::vector<std::size_t> start;
  std::vector<std::uint32_t> target;
};

Adjacency forest_adjacency(std::size_t n, const std::vector<Edge>& tree) {
  Adjacency adj;
  adj.start.assign(n + 1, 0);
  for (const Edge& e : tree) {
    ++adj.start[e.a + 1];
    ++adj.start[e.b + 1];
  }
  std::partial_sum(adj.start.begin(), adj.start.end(), adj.start.begin());
  adj.target.resize(2 * tree.size());
  std::vector<std::size_t> fill(adj.start.begin(), adj.start.end() - 1);
  for (const Edge& e : tree) {
    adj.target[fill[e.a]++] = e.b;
    adj.target[fill[e.b]++] = e.a;
  }
  return adj;
}

// One seed per component: the point farthest from the component's centroid (the first in
// spatial order on ties). Seeds are listed in order of each component's first point.
struct Seed {
  std::uint32_t point;
  Eigen::Vector3d centroid;
};

std::vector<Seed> component_seeds(const Points& positions, DisjointSets& sets) {
  const auto n = static_cast<std::uint32_t>(positions.rows());
  std::vector<std::uint32_t> component(n);
  std::vector<std::uint32_t> id_of_root(n, UINT32_MAX);
  std::vector<Eigen::Vector3d> sum;
  std::vector<std::size_t> count;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t root = sets.find(i);
    if (id_of_root[root] == UINT32_MAX) {
      id_of_root[root] = static_cast<std::uint32_t>(sum.size());
      sum.emplace_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    component[i] = id_of_root[root];
    sum[component[i]] += positions.row(i).transpose().cast<double>();
    ++count[component[i]];
  }
  std::vector<Seed> seeds(sum.size());
  std::vector<double> best(sum.size(), -1.0);
  for (std::size_t c = 0; c < sum.size(); ++c) seeds[c].centroid = sum[c] / static_cast<double>(count[c]);
  for (std::uint32_t i = 0; i < n; ++i) {
    Seed& s = seeds[component[i]];
    const double d = (positions.row(i).transpose().cast<double>() - s.centroid).squaredNorm();
    if (d > best[component[i]]) {
      best[component[i]] = d;
      s.point = i;
    }
  }
  return seeds;
}

// Breadth-first walk from the seed, flipping each child to agree with its (already oriented)
// parent.
void walk_from(const Seed& seed, const Points& positions, const Adjacency& adj, std::vector<char>& visited,
               Points& normals, std::vector<std::uint32_t>& queue) {
  const Eigen::Vector3d outward = positions.row(seed.point).transpose().cast<double>() - seed.centroid;
  if (normals.row(seed.point).transpose().cast<double>().dot(outward) < 0.0) normals.row(seed.point) *= -1.0f;
  queue.clear();
  queue.push_back(seed.point);
  visited[seed.point] = 1;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t parent = queue[head];
    for (std::size_t e = adj.start[parent]; e < adj.start[parent + 1]; ++e) {
      const std::uint32_t child = adj.target[e];
      if (visited[child]) continue;
      visited[child] = 1;
      if (normals.row(child).dot(normals.row(parent)) < 0.0f) normals.row(child) *= -1.0f;
      queue.push_back(child);
    }
  }
}

}  // namespace

Points orient_normals_by_propagation(const Points& positions, const Points& normals,
                                     const NormalPropagationOptions& options, Progress& progress) {
  const char* what = "orient_normals_by_propagation";
  INFERMOD_CHECK(options.k >= 1, what << ": k must be >= 1, got " << options.k);
  detail::check_normals_match(positions, normals, what);
  detail::check_finite_positions(positions, what);
  INFERMOD_CHECK(normals.allFinite(), what << ": normals contain NaN or infinite values");
  INFERMOD_CHECK(positions.rows() < static_cast<Eigen::Index>(UINT32_MAX / 2),
                 what << ": " << positions.rows() << " points are too many");
  progress.step(0.0, kStage);
  const auto n = static_cast<std::size_t>(positions.rows());
  if (n == 0) return normals;

  // Everything below works on a Morton-ordered copy: graph rows, normals and union-find entries
  // of neighboring points then share cache lines (about 2x faster on 1M shuffled points).
  const Indices order = spatial_order(positions);
  const Points sorted_positions = rows_in_order(positions, order);
  Points oriented = rows_in_order(normals, order);
  std::vector<Edge> tree;
  DisjointSets sets(n);
  {
    const NeighborIndices graph = neighbor_graph(sorted_positions, options.k, progress);
    progress.step(0.4, kStage);
    std::vector<Edge> edges = weighted_edges(sorted_positions, oriented, graph);
    progress.step(0.5, kStage);
    tree = spanning_forest(edges, sets, progress);
  }
  progress.step(0.9, kStage);
  const Adjacency adj = forest_adjacency(n, tree);
  std::vector<char> visited(n, 0);
  std::vector<std::uint32_t> queue;
  queue.reserve(n);
  for (const Seed& seed : component_seeds(sorted_positions, sets))
    walk_from(seed, sorted_positions, adj, visited, oriented, queue);

  Points out(positions.rows(), 3);
  for (std::size_t s = 0; s < n; ++s) out.row(order[s]) = oriented.row(static_cast<Eigen::Index>(s));
  progress.report(1.0, kStage);
  return out;
}

}  // namespace infermod
