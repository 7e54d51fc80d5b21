#include "infermod/geometry/weld_seams.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

namespace {

/// Passes of the T-junction split: one suffices when both sides of a seam are cut at points of
/// one curve; a second catches vertices that land on an edge made by the first.
constexpr int kMaxSplitPasses = 4;

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    std::size_t h = 1469598103934665603ull;
    for (const auto v : c) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
    return h;
  }
};

std::uint64_t edge_key(int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); }

/// Merges vertices within tol (the first of a cluster stays); returns how many were merged.
std::int32_t weld_vertices(TriangleMeshD& m, double tol) {
  const double cell = 2 * tol;
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, CellHash> grid;
  std::vector<int> to(m.vertices.size());
  std::int32_t merged = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d& p = m.vertices[i];
    const std::array<std::int64_t, 3> c{static_cast<std::int64_t>(std::floor(p.x() / cell)),
                                        static_cast<std::int64_t>(std::floor(p.y() / cell)),
                                        static_cast<std::int64_t>(std::floor(p.z() / cell))};
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (const int j : it->second)
            if ((m.vertices[static_cast<std::size_t>(j)] - p).norm() <= tol) {
              found = j;
              break;
            }
        }
    if (found >= 0) {
      to[i] = found;
      ++merged;
    } else {
      to[i] = static_cast<int>(i);
      grid[c].push_back(static_cast<int>(i));
    }
  }
  for (Eigen::Vector3i& f : m.faces)
    for (int k = 0; k < 3; ++k) f[k] = to[static_cast<std::size_t>(f[k])];
  return merged;
}

std::int32_t drop_collapsed(TriangleMeshD& m) {
  const auto before = m.faces.size();
  m.faces.erase(std::remove_if(m.faces.begin(), m.faces.end(),
                               [](const Eigen::Vector3i& f) { return f[0] == f[1] || f[1] == f[2] || f[2] == f[0]; }),
                m.faces.end());
  return static_cast<std::int32_t>(before - m.faces.size());
}

/// One pass of the T-junction split; returns the edges split.
std::int32_t split_t_junctions(TriangleMeshD& m, double tol) {
  std::unordered_set<std::uint64_t> directed;
  for (const Eigen::Vector3i& f : m.faces)
    for (int k = 0; k < 3; ++k) directed.insert(edge_key(f[k], f[(k + 1) % 3]));
  // Boundary edges: (face, corner) whose edge has no reverse.
  std::vector<std::pair<std::size_t, int>> boundary;
  std::vector<int> verts;
  for (std::size_t fi = 0; fi < m.faces.size(); ++fi)
    for (int k = 0; k < 3; ++k) {
      const int a = m.faces[fi][k], b = m.faces[fi][(k + 1) % 3];
      if (directed.count(edge_key(b, a))) continue;
      boundary.emplace_back(fi, k);
      verts.push_back(a);
      verts.push_back(b);
    }
  if (boundary.empty()) return 0;
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  Points vp(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) vp.row(static_cast<Eigen::Index>(i)) = m.vertices[static_cast<std::size_t>(verts[i])].cast<float>().transpose();
  const KdTree tree(vp);
  // Per face and corner: the vertices to insert on that edge, by parameter.
  std::unordered_map<std::size_t, std::array<std::vector<std::pair<double, int>>, 3>> inserts;
  std::int32_t split = 0;
  for (const auto& [fi, k] : boundary) {
    const int a = m.faces[fi][k], b = m.faces[fi][(k + 1) % 3];
    const Eigen::Vector3d pa = m.vertices[static_cast<std::size_t>(a)], pb = m.vertices[static_cast<std::size_t>(b)];
    const double len = (pb - pa).norm();
    if (len <= tol) continue;
    const Eigen::Vector3d mid = 0.5 * (pa + pb);
    // float search radius with slack; the test below is exact in double.
    const float radius = static_cast<float>(0.5 * len + tol) * 1.0001f + 1e-6f;
    std::vector<std::pair<double, int>> on;
    for (const std::int32_t qi : tree.radius(mid.cast<float>(), radius)) {
      const int v = verts[static_cast<std::size_t>(qi)];
      if (v == a || v == b) continue;
      const Eigen::Vector3d pv = m.vertices[static_cast<std::size_t>(v)];
      const double t = (pv - pa).dot(pb - pa) / (len * len);
      if (t * len <= tol || (1 - t) * len <= tol) continue;
      if ((pa + t * (pb - pa) - pv).norm() > tol) continue;
      on.emplace_back(t, v);
    }
    if (on.empty()) continue;
    std::sort(on.begin(), on.end());
    inserts[fi][static_cast<std::size_t>(k)] = std::move(on);
    ++split;
  }
  if (split == 0) return 0;
  std::vector<Eigen::Vector3i> out;
  out.reserve(m.faces.size() + 4 * inserts.size());
  for (std::size_t fi = 0; fi < m.faces.size(); ++fi) {
    const auto it = inserts.find(fi);
    if (it == inserts.end()) {
      out.push_back(m.faces[fi]);
      continue;
    }
    const Eigen::Vector3i f = m.faces[fi];
    int edges_with = 0, which = 0;
    for (int k = 0; k < 3; ++k)
      if (!it->second[static_cast<std::size_t>(k)].empty()) ++edges_with, which = k;
    std::vector<int> poly;  // the face's boundary with the inserted vertices, in order
    for (int k = 0; k < 3; ++k) {
      poly.push_back(f[k]);
      for (const auto& tv : it->second[static_cast<std::size_t>(k)]) poly.push_back(tv.second);
    }
    if (edges_with == 1) {
      // Fan from the corner opposite the split edge: no new vertex, no degenerate triangle.
      const int c = f[(which + 2) % 3];
      std::vector<int> chain{f[which]};
      for (const auto& tv : it->second[static_cast<std::size_t>(which)]) chain.push_back(tv.second);
      chain.push_back(f[(which + 1) % 3]);
      for (std::size_t i = 0; i + 1 < chain.size(); ++i) out.emplace_back(chain[i], chain[i + 1], c);
    } else {
      // Split edges on two or three sides: a fan from a corner would hold collinear triangles,
      // so fan from the centroid (inside the convex polygon).
      m.vertices.push_back((m.vertices[static_cast<std::size_t>(f[0])] + m.vertices[static_cast<std::size_t>(f[1])] +
                            m.vertices[static_cast<std::size_t>(f[2])]) / 3.0);
      const int c = static_cast<int>(m.vertices.size()) - 1;
      for (std::size_t i = 0; i < poly.size(); ++i) out.emplace_back(poly[i], poly[(i + 1) % poly.size()], c);
    }
  }
  m.faces = std::move(out);
  return split;
}

void drop_unused_vertices(TriangleMeshD& m) {
  std::vector<int> to(m.vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (Eigen::Vector3i& f : m.faces)
    for (int k = 0; k < 3; ++k) {
      int& t = to[static_cast<std::size_t>(f[k])];
      if (t < 0) {
        t = static_cast<int>(kept.size());
        kept.push_back(m.vertices[static_cast<std::size_t>(f[k])]);
      }
      f[k] = t;
    }
  m.vertices = std::move(kept);
}

}  // namespace

WeldSeamsResult weld_seams(TriangleMeshD& m, double tol) {
  INFERMOD_CHECK(tol > 0 && std::isfinite(tol), "weld_seams: tolerance must be > 0, got " << tol);
  const int nv = static_cast<int>(m.vertices.size());
  for (const Eigen::Vector3i& f : m.faces)
    INFERMOD_CHECK(f.minCoeff() >= 0 && f.maxCoeff() < nv, "weld_seams: a face names a missing vertex");
  WeldSeamsResult r;
  r.welded = weld_vertices(m, tol);
  r.dropped_faces = drop_collapsed(m);
  for (int pass = 0; pass < kMaxSplitPasses; ++pass) {
    const std::int32_t s = split_t_junctions(m, tol);
    r.split_edges += s;
    if (s == 0) break;
  }
  drop_unused_vertices(m);
  return r;
}

}  // namespace infermod
