#include "infermod/eval/mesh_quality.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <vector>

#include "eval/detail/weld.h"
#include "infermod/base/error.h"
#include "infermod/spatial/ray_caster.h"

namespace infermod {

namespace {

struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void join(std::int32_t a, std::int32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

struct HalfEdge {
  std::int32_t lo, hi, face;
  bool forward;  // lo -> hi in the face's winding
  bool operator<(const HalfEdge& o) const { return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : face < o.face; }
};

}  // namespace

MeshTopology mesh_topology(const Mesh& mesh) {
  validate_mesh(mesh, "mesh_topology");
  const std::vector<std::int32_t> weld = detail::weld_identical(mesh.vertices);
  MeshTopology t;
  std::vector<std::array<std::int32_t, 3>> faces;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const std::array<std::int32_t, 3> w = {weld[mesh.faces(f, 0)], weld[mesh.faces(f, 1)], weld[mesh.faces(f, 2)]};
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
    faces.push_back(w);
  }
  t.faces = faces.size();
  std::vector<char> used(mesh.vertices.rows(), 0);
  for (const auto& f : faces)
    for (auto v : f) used[v] = 1;
  t.vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));

  std::vector<HalfEdge> he;
  he.reserve(faces.size() * 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const auto a = faces[f][c], b = faces[f][(c + 1) % 3];
      he.push_back({std::min(a, b), std::max(a, b), static_cast<std::int32_t>(f), a < b});
    }
  std::sort(he.begin(), he.end());
  DisjointSets comp(mesh.vertices.rows());
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && he[j].lo == he[i].lo && he[j].hi == he[i].hi) ++j;
    ++t.edges;
    const std::size_t n = j - i;
    if (n == 1) ++t.boundary_edges;
    else if (n > 2) ++t.nonmanifold_edges;
    else if (he[i].forward == he[i + 1].forward) ++t.misoriented_edges;
    comp.join(he[i].lo, he[i].hi);
    i = j;
  }
  std::set<std::int32_t> roots;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) roots.insert(comp.find(static_cast<std::int32_t>(v)));
  t.components = roots.size();

  // Vertex manifoldness: the faces around each vertex must form a single fan (connected
  // through edges at that vertex).
  std::vector<std::vector<std::int32_t>> around(mesh.vertices.rows());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (auto v : faces[f]) around[v].push_back(static_cast<std::int32_t>(f));
  for (std::size_t v = 0; v < around.size(); ++v) {
    const auto& fs = around[v];
    if (fs.size() < 2) continue;
    DisjointSets fan(fs.size());
    // Two faces around v are joined when they share another vertex (i.e. an edge at v).
    std::vector<std::pair<std::int32_t, std::int32_t>> other;  // (neighbor vertex, local face)
    for (std::size_t k = 0; k < fs.size(); ++k)
      for (auto w : faces[fs[k]])
        if (w != static_cast<std::int32_t>(v)) other.push_back({w, static_cast<std::int32_t>(k)});
    std::sort(other.begin(), other.end());
    for (std::size_t k = 1; k < other.size(); ++k)
      if (other[k].first == other[k - 1].first) fan.join(other[k].second, other[k - 1].second);
    std::size_t fans = 0;
    for (std::size_t k = 0; k < fs.size(); ++k) fans += fan.find(static_cast<std::int32_t>(k)) == static_cast<std::int32_t>(k);
    if (fans > 1) ++t.nonmanifold_vertices;
  }
  t.manifold = t.nonmanifold_edges == 0 && t.nonmanifold_vertices == 0;
  t.watertight = t.manifold && t.boundary_edges == 0 && t.misoriented_edges == 0 && t.faces > 0;
  return t;
}

std::size_t count_self_intersections(const Mesh& mesh) {
  validate_mesh(mesh, "count_self_intersections");
  INFERMOD_CHECK(mesh.faces.rows() > 0, "count_self_intersections: the mesh has no faces");
  const std::vector<std::int32_t> weld = detail::weld_identical(mesh.vertices);
  // Unique undirected edges between welded vertices.
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const auto a = weld[mesh.faces(f, c)], b = weld[mesh.faces(f, (c + 1) % 3)];
      if (a != b) edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const RayCaster caster(mesh.vertices, mesh.faces);
  const auto incident = [&](std::int32_t face, std::int32_t a, std::int32_t b) {
    for (int c = 0; c < 3; ++c) {
      const auto w = weld[mesh.faces(face, c)];
      if (w == a || w == b) return true;
    }
    return false;
  };
  // An edge a-b crosses a face when the segment, shortened by a relative epsilon at both ends (so
  // faces meeting it at a or b are not hit), hits a face that does not contain a or b.
  Points origins(edges.size(), 3), directions(edges.size(), 3);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    origins.row(e) = mesh.vertices.row(edges[e].first);
    directions.row(e) = mesh.vertices.row(edges[e].second) - mesh.vertices.row(edges[e].first);
  }
  std::size_t count = 0;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Eigen::Vector3f o = origins.row(e).transpose(), d = directions.row(e).transpose();
    const float len = d.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector3f u = d / len;
    float t0 = 1e-4f * len;
    const float t1 = (1 - 1e-4f) * len;
    // Skip hits on incident faces (e.g. when the edge runs inside a coplanar neighbor).
    for (int guard = 0; guard < 8 && t0 < t1; ++guard) {
      const RayHit h = caster.cast(o, u, t0, t1);
      if (!h.hit) break;
      if (!incident(h.face, edges[e].first, edges[e].second)) {
        ++count;
        break;
      }
      t0 = h.distance + 1e-4f * len;
    }
  }
  return count;
}

}  // namespace infermod
