#pragma once
// Analytic templates for the generate tests: boxes with a grid of vertices on every face, so
// that vertex groups (repeat slabs, interchange patches) can be picked by position.
#include <array>
#include <functional>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include "infermod/generate/annotations.h"
#include "infermod/geometry/mesh.h"
#include "infermod/sampling/surface_mesh.h"

namespace infermod::test {

/// A closed box [0, size.x] x [0, size.y] x [0, size.z] with a lattice of n[k] cells along axis
/// k on its faces; warp (optional) moves each vertex after placement. Outward-facing CCW faces.
inline Mesh lattice_box(Eigen::Vector3d size, std::array<int, 3> n,
                        const std::function<Eigen::Vector3d(Eigen::Vector3d)>& warp = {}) {
  std::map<std::array<int, 3>, int> ids;
  Mesh m;
  std::vector<Eigen::Vector3f> verts;
  std::vector<Eigen::Vector3i> faces;
  auto vid = [&](std::array<int, 3> c) {
    auto it = ids.find(c);
    if (it != ids.end()) return it->second;
    Eigen::Vector3d p(size.x() * c[0] / n[0], size.y() * c[1] / n[1], size.z() * c[2] / n[2]);
    if (warp) p = warp(p);
    verts.push_back(p.cast<float>());
    ids[c] = static_cast<int>(verts.size() - 1);
    return ids[c];
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = 0; i < n[a]; ++i)
        for (int j = 0; j < n[b]; ++j) {
          auto corner = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side ? n[axis] : 0;
            c[a] = i + di;
            c[b] = j + dj;
            return vid(c);
          };
          const int v00 = corner(0, 0), v10 = corner(1, 0), v11 = corner(1, 1), v01 = corner(0, 1);
          // (a, b, axis) is right-handed: CCW in (a, b) faces +axis.
          if (side) {
            faces.push_back({v00, v10, v11});
            faces.push_back({v00, v11, v01});
          } else {
            faces.push_back({v00, v11, v10});
            faces.push_back({v00, v01, v11});
          }
        }
    }
  m.vertices.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) m.vertices.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  m.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) m.faces.row(static_cast<Eigen::Index>(i)) = faces[i].transpose();
  return m;
}

/// Rows of points, written as a list of {x, y, z}.
inline PointsD pts(std::initializer_list<std::array<double, 3>> p) {
  PointsD m(static_cast<Eigen::Index>(p.size()), 3);
  Eigen::Index i = 0;
  for (const auto& q : p) m.row(i++) << q[0], q[1], q[2];
  return m;
}

/// Vertex ids whose position satisfies pred.
inline std::vector<std::int32_t> vertices_where(const Mesh& m, const std::function<bool(const Eigen::Vector3f&)>& pred) {
  std::vector<std::int32_t> ids;
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    if (pred(m.vertices.row(i).transpose())) ids.push_back(static_cast<std::int32_t>(i));
  return ids;
}

/// The block template of the tests: 2 x 1 x 1 (x primary), lattice of 8 x 4 x 4 cells, with the
/// slab 0.5 <= x <= 1.5 annotated as repeatable.
inline Mesh block_template() { return lattice_box({2, 1, 1}, {8, 4, 4}); }
inline Annotations block_annotations(const Mesh& m) {
  Annotations a;
  a.repeat = vertices_where(m, [](const Eigen::Vector3f& p) { return p.x() >= 0.5f - 1e-5f && p.x() <= 1.5f + 1e-5f; });
  return a;
}

/// The block with two interchangeable patches on its top face, one per half of the repeat slab
/// (the set is named "top").
inline Annotations pegged_block_annotations(const Mesh& m) {
  Annotations a = block_annotations(m);
  InterchangeSet s;
  s.name = "top";
  auto patch = [&](float x0) {
    return vertices_where(m, [x0](const Eigen::Vector3f& p) {
      return p.z() > 1 - 1e-5f && p.x() >= x0 - 1e-5f && p.x() <= x0 + 0.25f + 1e-5f && p.y() >= 0.25f - 1e-5f &&
             p.y() <= 0.75f + 1e-5f;
    });
  };
  s.parts = {patch(0.5f), patch(1.0f)};
  a.interchange.push_back(s);
  return a;
}

}  // namespace infermod::test
