#include "infermod/geometry/remove_degenerate_faces.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <vector>

namespace infermod {

DegenerateFaceRemoval remove_degenerate_faces(const Mesh& mesh) {
  DegenerateFaceRemoval out;
  const auto nf = mesh.faces.rows();
  const auto nv = mesh.vertices.rows();
  std::vector<Eigen::Index> kept_faces;
  // 0: no face uses it, 1: only degenerate faces do, 2: a face with area does.
  std::vector<std::uint8_t> use(static_cast<std::size_t>(nv), 0);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose().cast<double>();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose().cast<double>();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose().cast<double>();
    const double twice = (b - a).cross(c - a).norm();
    const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
    const bool flat = !(twice > 1e-12 * scale && twice > 0.0);
    for (int k = 0; k < 3; ++k) {
      auto& u = use[static_cast<std::size_t>(mesh.faces(f, k))];
      u = std::max<std::uint8_t>(u, flat ? 1 : 2);
    }
    if (!flat) kept_faces.push_back(f);
  }
  out.faces_removed = static_cast<std::size_t>(nf) - kept_faces.size();
  if (out.faces_removed == 0) {
    out.mesh = mesh;
    return out;
  }
  std::vector<std::int32_t> new_index(static_cast<std::size_t>(nv), -1);
  std::int32_t next = 0;
  for (Eigen::Index v = 0; v < nv; ++v)
    if (use[static_cast<std::size_t>(v)] != 1) new_index[static_cast<std::size_t>(v)] = next++;
  out.vertices_removed = static_cast<std::size_t>(nv - next);
  const bool normals = mesh.vertex_normals.rows() == nv && nv > 0;
  out.mesh.vertices.resize(next, 3);
  if (normals) out.mesh.vertex_normals.resize(next, 3);
  for (Eigen::Index v = 0; v < nv; ++v) {
    const std::int32_t n = new_index[static_cast<std::size_t>(v)];
    if (n < 0) continue;
    out.mesh.vertices.row(n) = mesh.vertices.row(v);
    if (normals) out.mesh.vertex_normals.row(n) = mesh.vertex_normals.row(v);
  }
  out.mesh.faces.resize(static_cast<Eigen::Index>(kept_faces.size()), 3);
  for (std::size_t k = 0; k < kept_faces.size(); ++k)
    for (int c = 0; c < 3; ++c)
      out.mesh.faces(static_cast<Eigen::Index>(k), c) = new_index[static_cast<std::size_t>(mesh.faces(kept_faces[k], c))];
  return out;
}

}  // namespace infermod
