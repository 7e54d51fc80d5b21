#pragma once
// Fixtures for the surface tests: noisy analytic samples, area-weighted samples of a mesh, and
// mesh checks (closed, manifold, orientation, distances) computed independently of the core.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/geometry/mesh.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod::test {

/// n points on a sphere with exact outward normals, every coordinate then perturbed by Gaussian
/// noise of standard deviation noise * radius ("1% noise" = 0.01).
inline PointCloud noisy_sphere(int n, float noise, float radius = 1.0f, unsigned seed = 7,
                               Eigen::Vector3f center = Eigen::Vector3f::Zero()) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  PointCloud c;
  c.positions.resize(n, 3);
  c.normals.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f d(g(rng), g(rng), g(rng));
    d.normalize();
    const Eigen::Vector3f e(g(rng), g(rng), g(rng));
    c.normals.row(i) = d.transpose();
    c.positions.row(i) = (center + radius * d + noise * radius * e).transpose();
  }
  return c;
}

/// n points on the surface of mesh, chosen with probability proportional to face area (uniform
/// barycentric coordinates), each with its face's unit normal.
inline PointCloud sample_mesh(const Mesh& mesh, int n, unsigned seed = 3) {
  std::vector<double> cumulative(static_cast<std::size_t>(mesh.faces.rows()));
  std::vector<Eigen::Vector3f> face_normal(cumulative.size());
  double total = 0;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const Eigen::Vector3f a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    const Eigen::Vector3f cr = (b - a).cross(c - a);
    total += 0.5 * cr.norm();
    cumulative[static_cast<std::size_t>(f)] = total;
    face_normal[static_cast<std::size_t>(f)] = cr.normalized();
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud out;
  out.positions.resize(n, 3);
  out.normals.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const auto f = static_cast<Eigen::Index>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) - cumulative.begin());
    const Eigen::Index ff = std::min<Eigen::Index>(f, mesh.faces.rows() - 1);
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1) { r1 = 1 - r1; r2 = 1 - r2; }
    const Eigen::Vector3f a = mesh.vertices.row(mesh.faces(ff, 0)), b = mesh.vertices.row(mesh.faces(ff, 1)),
                          c = mesh.vertices.row(mesh.faces(ff, 2));
    out.positions.row(i) = (a + static_cast<float>(r1) * (b - a) + static_cast<float>(r2) * (c - a)).transpose();
    out.normals.row(i) = face_normal[static_cast<std::size_t>(ff)].transpose();
  }
  return out;
}

struct TopologyReport {
  std::size_t edges = 0;
  std::size_t boundary_or_nonmanifold_edges = 0;  ///< undirected edges not in exactly two faces
  std::size_t misoriented_edges = 0;              ///< directed edges used twice (inconsistent winding)
  std::size_t degenerate_faces = 0;               ///< faces repeating a vertex
  bool closed_manifold() const {
    return edges > 0 && boundary_or_nonmanifold_edges == 0 && misoriented_edges == 0 && degenerate_faces == 0;
  }
};

/// Counts each undirected edge's faces and each directed edge's uses.
inline TopologyReport topology(const Mesh& m) {
  std::map<std::pair<int, int>, int> undirected, directed;
  TopologyReport r;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const int v[3] = {m.faces(f, 0), m.faces(f, 1), m.faces(f, 2)};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) ++r.degenerate_faces;
    for (int j = 0; j < 3; ++j) {
      const int a = v[j], b = v[(j + 1) % 3];
      ++undirected[{std::min(a, b), std::max(a, b)}];
      ++directed[{a, b}];
    }
  }
  r.edges = undirected.size();
  for (const auto& e : undirected) r.boundary_or_nonmanifold_edges += e.second != 2;
  for (const auto& e : directed) r.misoriented_edges += e.second != 1;
  return r;
}

/// Enclosed volume by the divergence theorem (positive for outward winding), in double.
inline double enclosed_volume(const Mesh& m) {
  double six = 0;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).cast<double>(), b = m.vertices.row(m.faces(f, 1)).cast<double>(),
                          c = m.vertices.row(m.faces(f, 2)).cast<double>();
    six += a.dot(b.cross(c));
  }
  return six / 6.0;
}

/// Distance from p to triangle abc (Ericson's region tests, written out).
inline float point_triangle_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                     const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const float denom = 1.0f / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

/// Distance from each query to mesh, taking the minimum over the `candidates` faces whose
/// centroids are nearest (an upper bound on the true distance, exact for reasonable meshes).
inline std::vector<float> distances_to_mesh(const Points& queries, const Mesh& mesh, int candidates = 24) {
  Points centroids(mesh.faces.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    centroids.row(f) = (mesh.vertices.row(mesh.faces(f, 0)) + mesh.vertices.row(mesh.faces(f, 1)) +
                        mesh.vertices.row(mesh.faces(f, 2))) / 3.0f;
  const KdTree tree(centroids);
  std::vector<float> out(static_cast<std::size_t>(queries.rows()));
  Indices idx;
  std::vector<float> sq;
  for (Eigen::Index i = 0; i < queries.rows(); ++i) {
    const Eigen::Vector3f p = queries.row(i).transpose();
    tree.knn(p, candidates, idx, sq);
    float best = std::numeric_limits<float>::infinity();
    for (const auto f : idx)
      best = std::min(best, point_triangle_distance(p, mesh.vertices.row(mesh.faces(f, 0)).transpose(),
                                                    mesh.vertices.row(mesh.faces(f, 1)).transpose(),
                                                    mesh.vertices.row(mesh.faces(f, 2)).transpose()));
    out[static_cast<std::size_t>(i)] = best;
  }
  return out;
}

/// Runs fn and returns the message of the infermod::Error it throws ("" when it throws none).
template <class F>
std::string error_message(F&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace infermod::test
