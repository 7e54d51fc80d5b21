#pragma once
// Closed analytic meshes for the scan and eval tests.
#include <cmath>
#include <vector>

#include "infermod/geometry/mesh.h"

namespace infermod::test {

/// Axis-aligned box [lo, hi], 12 outward-wound triangles.
inline Mesh box_mesh(Eigen::Vector3f lo = Eigen::Vector3f::Zero(), Eigen::Vector3f hi = Eigen::Vector3f::Ones()) {
  Mesh m;
  m.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.vertices.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  m.faces.resize(12, 3);
  m.faces << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,         // z = hi
      0, 1, 4, 1, 5, 4,         // y = lo
      2, 6, 3, 3, 6, 7,         // y = hi
      0, 4, 2, 2, 4, 6,         // x = lo
      1, 3, 5, 3, 7, 5;         // x = hi
  return m;
}

/// Closed cylinder of radius r about the z axis from z = 0 to z = h, n segments.
inline Mesh cylinder_mesh(float r, float h, int n = 64) {
  Mesh m;
  m.vertices.resize(2 * n + 2, 3);
  for (int i = 0; i < n; ++i) {
    const float a = 2 * 3.14159265f * i / n;
    m.vertices.row(i) << r * std::cos(a), r * std::sin(a), 0;
    m.vertices.row(n + i) << r * std::cos(a), r * std::sin(a), h;
  }
  m.vertices.row(2 * n) << 0, 0, 0;
  m.vertices.row(2 * n + 1) << 0, 0, h;
  m.faces.resize(4 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.faces.row(4 * i) << i, j, n + j;
    m.faces.row(4 * i + 1) << i, n + j, n + i;
    m.faces.row(4 * i + 2) << 2 * n, j, i;
    m.faces.row(4 * i + 3) << 2 * n + 1, n + i, n + j;
  }
  return m;
}

/// A prism of a counter-clockwise (x, z) profile extruded along y, outward wound; the caps are
/// fanned from vertex 0 (which must see every other vertex).
inline Mesh prism_mesh(const std::vector<Eigen::Vector2f>& profile, float depth) {
  const int n = static_cast<int>(profile.size());
  Mesh m;
  m.vertices.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    m.vertices.row(i) << profile[static_cast<std::size_t>(i)].x(), -depth / 2, profile[static_cast<std::size_t>(i)].y();
    m.vertices.row(n + i) << profile[static_cast<std::size_t>(i)].x(), depth / 2, profile[static_cast<std::size_t>(i)].y();
  }
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    f.push_back({i, n + j, j}), f.push_back({i, n + i, n + j});
  }
  for (int i = 1; i < n - 1; ++i) f.push_back({0, i, i + 1}), f.push_back({n, n + i + 1, n + i});
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.faces.row(static_cast<Eigen::Index>(k)) = f[k].transpose();
  return m;
}

/// A box [-0.5, 0.5] x [-0.4, 0.4] x [-0.3, 0.3] with a small box standing on its top near one
/// corner: no rotation but the identity maps it onto itself, yet it is compact (a stand-in for
/// the bunny or a notched box).
inline Mesh bumped_box_mesh() {
  const Mesh a = box_mesh(Eigen::Vector3f(-0.5f, -0.4f, -0.3f), Eigen::Vector3f(0.5f, 0.4f, 0.3f));
  const Mesh b = box_mesh(Eigen::Vector3f(0.15f, 0.1f, 0.3f), Eigen::Vector3f(0.45f, 0.35f, 0.5f));
  Mesh m;
  m.vertices.resize(16, 3);
  m.vertices << a.vertices, b.vertices;
  m.faces.resize(24, 3);
  m.faces << a.faces, (b.faces.array() + 8).matrix();
  return m;
}

}  // namespace infermod::test
