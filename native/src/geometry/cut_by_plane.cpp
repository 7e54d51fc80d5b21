#include "infermod/geometry/cut_by_plane.h"

#include <map>
#include <utility>

namespace infermod {

namespace {

/// -1, 0, +1: below, on (within eps), above the plane.
int side_of(double s, double eps) { return s > eps ? 1 : (s < -eps ? -1 : 0); }

}  // namespace

std::int32_t cut_by_plane(TriangleMeshD& m, const Eigen::Vector3d& n, double offset, double eps) {
  std::vector<double> dist(m.vertices.size());
  std::vector<int> side(m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    dist[i] = n.dot(m.vertices[i]) - offset;
    side[i] = side_of(dist[i], eps);
  }
  std::map<std::pair<int, int>, int> cut_vertex;  // per undirected edge, so both faces share it
  auto cut = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto it = cut_vertex.find(key);
    if (it != cut_vertex.end()) return it->second;
    // Interpolate from the lower index so both faces of the edge compute the same point.
    const int p = key.first, q = key.second;
    const double t = dist[p] / (dist[p] - dist[q]);
    m.vertices.push_back(m.vertices[p] + t * (m.vertices[q] - m.vertices[p]));
    const int id = static_cast<int>(m.vertices.size()) - 1;
    cut_vertex.emplace(key, id);
    return id;
  };
  std::vector<Eigen::Vector3i> out;
  out.reserve(m.faces.size());
  std::int32_t split = 0;
  for (const Eigen::Vector3i& f : m.faces) {
    int lo = 0, hi = 0;
    for (int k = 0; k < 3; ++k) {
      lo += side[f[k]] < 0;
      hi += side[f[k]] > 0;
    }
    if (lo == 0 || hi == 0) {
      out.push_back(f);
      continue;
    }
    ++split;
    // Rotate so the vertex alone on its side (or the vertex on the plane) comes first.
    int r = 0;
    for (int k = 0; k < 3; ++k) {
      const int s0 = side[f[k]], s1 = side[f[(k + 1) % 3]], s2 = side[f[(k + 2) % 3]];
      if (s0 == 0 || (s1 == s2 && s1 != s0)) {
        r = k;
        break;
      }
    }
    const int a = f[r], b = f[(r + 1) % 3], c = f[(r + 2) % 3];
    if (side[a] == 0) {  // b and c on opposite sides: one cut, two triangles
      const int bc = cut(b, c);
      out.emplace_back(a, b, bc);
      out.emplace_back(a, bc, c);
    } else {  // a alone: two cuts, a triangle and a quad
      const int ab = cut(a, b), ca = cut(c, a);
      out.emplace_back(a, ab, ca);
      out.emplace_back(ab, b, c);
      out.emplace_back(ab, c, ca);
    }
  }
  m.faces = std::move(out);
  return split;
}

void keep_below_plane(TriangleMeshD& m, const Eigen::Vector3d& n, double offset, double eps) {
  std::vector<Eigen::Vector3i> out;
  out.reserve(m.faces.size());
  for (const Eigen::Vector3i& f : m.faces) {
    int hi = 0, on = 0;
    for (int k = 0; k < 3; ++k) {
      const int s = side_of(n.dot(m.vertices[f[k]]) - offset, eps);
      hi += s > 0;
      on += s == 0;
    }
    if (hi > 0) continue;
    if (on == 3) {
      const Eigen::Vector3d& p = m.vertices[f[0]];
      if ((m.vertices[f[1]] - p).cross(m.vertices[f[2]] - p).dot(n) <= 0) continue;
    }
    out.push_back(f);
  }
  m.faces = std::move(out);
}

}  // namespace infermod
