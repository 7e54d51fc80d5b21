#include "infermod/surface/remove_small_components.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "infermod/base/error.h"

namespace infermod {

namespace {

// Union-find over vertices with path halving; the smaller root wins so the labels do not
// depend on the order of the unions.
struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t v) {
    while (parent[v] != v) {
      parent[v] = parent[parent[v]];
      v = parent[v];
    }
    return v;
  }
  void join(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) parent[b] = a; else parent[a] = b;
  }
};

// Six times the signed volume of the tetrahedron (origin, a, b, c); summing it over a closed
// surface gives six times the enclosed volume (divergence theorem). Coordinates are taken
// relative to origin so that a mesh far from (0, 0, 0) does not lose precision.
double tetra6(const Mesh& m, const Eigen::Vector3d& origin, Eigen::Index f) {
  const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).transpose().cast<double>() - origin;
  const Eigen::Vector3d b = m.vertices.row(m.faces(f, 1)).transpose().cast<double>() - origin;
  const Eigen::Vector3d c = m.vertices.row(m.faces(f, 2)).transpose().cast<double>() - origin;
  return a.dot(b.cross(c));
}

Eigen::Vector3d reference_point(const Mesh& m) {
  return m.vertices.rows() ? Eigen::Vector3d(m.vertices.row(0).transpose().cast<double>()) : Eigen::Vector3d::Zero();
}

}  // namespace

double signed_volume(const Mesh& mesh) {
  const Eigen::Vector3d origin = reference_point(mesh);
  double six = 0;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) six += tetra6(mesh, origin, f);
  return six / 6.0;
}

ComponentRemovalResult remove_small_components(Mesh& mesh, double min_volume_fraction) {
  INFERMOD_CHECK(std::isfinite(min_volume_fraction) && min_volume_fraction >= 0.0 && min_volume_fraction <= 1.0,
                 "remove_small_components: min_volume_fraction must be in [0, 1], got " << min_volume_fraction);
  validate_mesh(mesh, "remove_small_components input");
  ComponentRemovalResult result;
  const auto nv = static_cast<std::size_t>(mesh.vertices.rows());
  const Eigen::Index nf = mesh.faces.rows();
  if (nf == 0) return result;

  DisjointSets sets(nv);
  for (Eigen::Index f = 0; f < nf; ++f) {
    sets.join(mesh.faces(f, 0), mesh.faces(f, 1));
    sets.join(mesh.faces(f, 0), mesh.faces(f, 2));
  }
  // Dense component labels in order of first appearance among the faces.
  std::vector<std::int32_t> label(nv, -1);
  std::vector<std::int32_t> face_component(static_cast<std::size_t>(nf));
  std::vector<double> six_volume;
  const Eigen::Vector3d origin = reference_point(mesh);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const std::int32_t root = sets.find(mesh.faces(f, 0));
    if (label[root] < 0) {
      label[root] = static_cast<std::int32_t>(six_volume.size());
      six_volume.push_back(0.0);
    }
    face_component[static_cast<std::size_t>(f)] = label[root];
    six_volume[label[root]] += tetra6(mesh, origin, f);
  }
  result.components = six_volume.size();
  double largest = 0;
  for (const double v : six_volume) largest = std::max(largest, std::fabs(v));
  const double threshold = min_volume_fraction * largest;
  std::vector<char> keep(six_volume.size());
  for (std::size_t c = 0; c < six_volume.size(); ++c) {
    keep[c] = std::fabs(six_volume[c]) >= threshold;
    if (!keep[c]) ++result.removed;
  }
  if (result.removed == 0) return result;

  // Compact faces, then vertices (in their original order).
  std::vector<std::int32_t> remap(nv, -1);
  Eigen::Index kept_faces = 0;
  for (Eigen::Index f = 0; f < nf; ++f)
    if (keep[face_component[static_cast<std::size_t>(f)]]) {
      mesh.faces.row(kept_faces++) = mesh.faces.row(f);
      for (int j = 0; j < 3; ++j) remap[mesh.faces(f, j)] = 0;
    }
  mesh.faces.conservativeResize(kept_faces, 3);
  std::int32_t next = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (remap[v] == 0) {
      remap[v] = next;
      mesh.vertices.row(next) = mesh.vertices.row(static_cast<Eigen::Index>(v));
      if (mesh.vertex_normals.rows()) mesh.vertex_normals.row(next) = mesh.vertex_normals.row(static_cast<Eigen::Index>(v));
      ++next;
    }
  mesh.vertices.conservativeResize(next, 3);
  if (mesh.vertex_normals.rows()) mesh.vertex_normals.conservativeResize(next, 3);
  for (Eigen::Index f = 0; f < kept_faces; ++f)
    for (int j = 0; j < 3; ++j) mesh.faces(f, j) = remap[mesh.faces(f, j)];
  return result;
}

}  // namespace infermod
