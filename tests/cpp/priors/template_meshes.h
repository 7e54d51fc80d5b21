#pragma once
// Analytic template meshes for the sampling and prior tests: a cube, a UV sphere and a
// thick-walled tube, each oriented counter-clockwise seen from outside.
#include <Eigen/Geometry>
#include <cmath>
#include <array>
#include <vector>

#include "infermod/geometry/point_cloud.h"

namespace infermod::test {

struct TestMesh {
  Points vertices;
  Faces faces;
};

/// Collects vertices and quads; each quad is split into two triangles oriented so that their
/// normal agrees with the outward direction given for it.
class MeshBuilder {
 public:
  int vertex(const Eigen::Vector3d& p) {
    v_.push_back(p);
    return static_cast<int>(v_.size()) - 1;
  }
  void triangle(int a, int b, int c, const Eigen::Vector3d& outward) {
    const Eigen::Vector3d n = (v_[b] - v_[a]).cross(v_[c] - v_[a]);
    if (n.dot(outward) < 0) std::swap(b, c);
    f_.push_back({a, b, c});
  }
  void quad(int a, int b, int c, int d, const Eigen::Vector3d& outward) {
    triangle(a, b, c, outward);
    triangle(a, c, d, outward);
  }
  TestMesh build() const {
    TestMesh m;
    m.vertices.resize(static_cast<Eigen::Index>(v_.size()), 3);
    for (std::size_t i = 0; i < v_.size(); ++i) m.vertices.row(static_cast<Eigen::Index>(i)) = v_[i].cast<float>().transpose();
    m.faces.resize(static_cast<Eigen::Index>(f_.size()), 3);
    for (std::size_t i = 0; i < f_.size(); ++i) m.faces.row(static_cast<Eigen::Index>(i)) << f_[i][0], f_[i][1], f_[i][2];
    return m;
  }

 private:
  std::vector<Eigen::Vector3d> v_;
  std::vector<std::array<int, 3>> f_;
};

/// The cube [0, side]^3 with each face split into k x k quads. Each face has its own vertices
/// (so vertices along the cube's edges are duplicated: the adjacency must weld them).
inline TestMesh cube_mesh(int k = 1, double side = 1.0) {
  MeshBuilder b;
  for (int axis = 0; axis < 3; ++axis)
    for (int side_sign = 0; side_sign < 2; ++side_sign) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      Eigen::Vector3d outward = Eigen::Vector3d::Zero();
      outward[axis] = side_sign ? 1.0 : -1.0;
      std::vector<int> id((k + 1) * (k + 1));
      for (int i = 0; i <= k; ++i)
        for (int j = 0; j <= k; ++j) {
          Eigen::Vector3d p;
          p[axis] = side_sign * side, p[u] = side * i / k, p[w] = side * j / k;
          id[i * (k + 1) + j] = b.vertex(p);
        }
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j)
          b.quad(id[i * (k + 1) + j], id[(i + 1) * (k + 1) + j], id[(i + 1) * (k + 1) + j + 1], id[i * (k + 1) + j + 1], outward);
    }
  return b.build();
}

/// A UV sphere of the given radius centered at the origin: rings x segments, single-vertex poles.
inline TestMesh sphere_mesh(int rings = 24, int segments = 48, double radius = 1.0) {
  MeshBuilder b;
  const int north = b.vertex({0, 0, radius});
  std::vector<std::vector<int>> ring(rings - 1);
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      ring[i - 1].push_back(b.vertex(radius * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta))));
    }
  }
  const int south = b.vertex({0, 0, -radius});
  for (int j = 0; j < segments; ++j) {
    const int j1 = (j + 1) % segments;
    const Eigen::Vector3d top = Eigen::Vector3d(std::cos(2 * M_PI * (j + 0.5) / segments), std::sin(2 * M_PI * (j + 0.5) / segments), 1);
    b.triangle(north, ring[0][j], ring[0][j1], top);
    const Eigen::Vector3d bottom(top.x(), top.y(), -1);
    b.triangle(south, ring[rings - 2][j1], ring[rings - 2][j], bottom);
    for (int i = 0; i + 1 < rings - 1; ++i) {
      const double theta = M_PI * (i + 1.5) / rings, phi = 2 * M_PI * (j + 0.5) / segments;
      const Eigen::Vector3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      b.quad(ring[i][j], ring[i + 1][j], ring[i + 1][j1], ring[i][j1], dir);
    }
  }
  return b.build();
}

/// A closed thick-walled tube along z from 0 to length: outer radius outer, inner radius inner,
/// segments around, slices along; annular caps at both ends. Inner wall faces point at the axis.
inline TestMesh tube_mesh(double outer = 1.0, double inner = 0.7, double length = 8.0, int segments = 48, int slices = 32) {
  MeshBuilder b;
  std::vector<std::vector<int>> o(slices + 1), in(slices + 1);
  for (int s = 0; s <= slices; ++s)
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments, z = length * s / slices;
      o[s].push_back(b.vertex({outer * std::cos(phi), outer * std::sin(phi), z}));
      in[s].push_back(b.vertex({inner * std::cos(phi), inner * std::sin(phi), z}));
    }
  for (int s = 0; s < slices; ++s)
    for (int j = 0; j < segments; ++j) {
      const int j1 = (j + 1) % segments;
      const double phi = 2 * M_PI * (j + 0.5) / segments;
      const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0);
      b.quad(o[s][j], o[s][j1], o[s + 1][j1], o[s + 1][j], radial);
      b.quad(in[s][j], in[s][j1], in[s + 1][j1], in[s + 1][j], -radial);
    }
  for (int j = 0; j < segments; ++j) {
    const int j1 = (j + 1) % segments;
    b.quad(o[0][j], o[0][j1], in[0][j1], in[0][j], {0, 0, -1});
    b.quad(o[slices][j], o[slices][j1], in[slices][j1], in[slices][j], {0, 0, 1});
  }
  return b.build();
}

}  // namespace infermod::test
