#include "infermod/sampling/surface_mesh.h"

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "infermod/base/error.h"
#include "infermod/geometry/bounds.h"
#include "infermod/geometry/mesh.h"

namespace infermod {
namespace {

/// Welded vertex ids: the first vertex index at each bitwise-identical position.
std::vector<std::int32_t> weld_exact(const Points& vertices) {
  struct Key {
    std::uint32_t x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint32_t w : {k.x, k.y, k.z}) h = (h ^ w) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  auto bits = [](float f) {
    if (f == 0.0f) f = 0.0f;  // -0 and +0 are the same position
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
  };
  std::unordered_map<Key, std::int32_t, KeyHash> first;
  first.reserve(static_cast<std::size_t>(vertices.rows()));
  std::vector<std::int32_t> id(static_cast<std::size_t>(vertices.rows()));
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    const Key k{bits(vertices(i, 0)), bits(vertices(i, 1)), bits(vertices(i, 2))};
    id[static_cast<std::size_t>(i)] = first.emplace(k, static_cast<std::int32_t>(i)).first->second;
  }
  return id;
}

}  // namespace

SurfaceMesh build_surface_mesh(const Points& vertices, const Faces& faces) {
  INFERMOD_CHECK(vertices.rows() > 0 && faces.rows() > 0,
                 "the template mesh is empty (" << vertices.rows() << " vertices, " << faces.rows() << " faces)");
  Mesh check;
  check.vertices = vertices;
  check.faces = faces;
  validate_mesh(check, "template mesh");

  SurfaceMesh s;
  s.vertices = vertices;
  s.faces = faces;
  const std::int32_t nf = s.face_count();
  s.face_normals.setZero(nf, 3);
  s.face_areas.assign(static_cast<std::size_t>(nf), 0.0);
  for (std::int32_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = s.corner(f, 0), b = s.corner(f, 1), c = s.corner(f, 2);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double twice = n.norm();
    // Faces whose area is below float precision relative to their edges are degenerate.
    const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
    if (twice > 1e-12 * scale && twice > 0.0) {
      s.face_areas[static_cast<std::size_t>(f)] = 0.5 * twice;
      s.face_normals.row(f) = (n / twice).transpose();
    }
    s.total_area += s.face_areas[static_cast<std::size_t>(f)];
  }
  s.edge_directions.setZero(3 * static_cast<Eigen::Index>(nf), 3);
  s.edge_outwards.setZero(3 * static_cast<Eigen::Index>(nf), 3);
  for (std::int32_t f = 0; f < nf; ++f) {
    if (s.face_areas[static_cast<std::size_t>(f)] == 0.0) continue;
    const Eigen::Vector3d n = s.face_normals.row(f).transpose();
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d u = (s.corner(f, (e + 1) % 3) - s.corner(f, e)).normalized();
      s.edge_directions.row(3 * f + e) = u.transpose();
      s.edge_outwards.row(3 * f + e) = u.cross(n).normalized().transpose();
    }
  }
  INFERMOD_CHECK(s.total_area > 0.0, "the template mesh has zero surface area (all " << nf << " faces are degenerate)");
  s.diagonal = bounding_box(vertices).diagonal();

  // Unique edges over welded vertices; each directed face edge looks up its undirected edge.
  const std::vector<std::int32_t> weld = weld_exact(vertices);
  std::unordered_map<std::uint64_t, std::int32_t> edge_id;
  edge_id.reserve(static_cast<std::size_t>(nf) * 2);
  std::vector<std::int32_t> face_edge(static_cast<std::size_t>(nf) * 3);
  for (std::int32_t f = 0; f < nf; ++f) {
    for (int e = 0; e < 3; ++e) {
      std::int32_t u = weld[static_cast<std::size_t>(faces(f, e))], v = weld[static_cast<std::size_t>(faces(f, (e + 1) % 3))];
      if (u > v) std::swap(u, v);
      const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(u)) << 32) | static_cast<std::uint32_t>(v);
      auto [it, added] = edge_id.emplace(key, static_cast<std::int32_t>(s.edges.size()));
      if (added) {
        s.edges.push_back({u, v});
        s.edge_face_count.push_back(0);
        s.edge_faces.push_back({-1, -1});
      }
      face_edge[static_cast<std::size_t>(3 * f + e)] = it->second;
      if (u == v || s.face_areas[static_cast<std::size_t>(f)] == 0.0) continue;  // collapsed edge or degenerate face
      auto& count = s.edge_face_count[static_cast<std::size_t>(it->second)];
      auto& two = s.edge_faces[static_cast<std::size_t>(it->second)];
      if (count < 2) two[static_cast<std::size_t>(count)] = f;
      ++count;
    }
  }
  s.face_edges.resize(nf, 3);
  for (std::int32_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) s.face_edges(f, e) = face_edge[static_cast<std::size_t>(3 * f + e)];
  s.across.setConstant(nf, 3, -1);
  for (std::int32_t f = 0; f < nf; ++f) {
    if (s.face_areas[static_cast<std::size_t>(f)] == 0.0) continue;
    for (int e = 0; e < 3; ++e) {
      const auto id = static_cast<std::size_t>(face_edge[static_cast<std::size_t>(3 * f + e)]);
      if (s.edge_face_count[id] != 2) continue;
      s.across(f, e) = s.edge_faces[id][0] == f ? s.edge_faces[id][1] : s.edge_faces[id][0];
    }
  }
  return s;
}

}  // namespace infermod
