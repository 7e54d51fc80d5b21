#include "infermod/priors/feature_weight.h"

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {
namespace {

/// Length of the part of segment ab inside the sphere (center c, radius r).
double clipped_length(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (len == 0.0) return 0.0;
  const Eigen::Vector3d u = d / len;
  // |a + t u - c|^2 = r^2  ->  t^2 + 2 t (u.(a-c)) + |a-c|^2 - r^2 = 0
  const double half_b = u.dot(a - c);
  const double disc = half_b * half_b - ((a - c).squaredNorm() - r * r);
  if (disc <= 0.0) return 0.0;
  const double s = std::sqrt(disc);
  const double t0 = std::max(0.0, -half_b - s), t1 = std::min(len, -half_b + s);
  return std::max(0.0, t1 - t0);
}

}  // namespace

std::vector<std::int32_t> feature_edges(const SurfaceMesh& mesh, double dihedral_degrees) {
  INFERMOD_CHECK(std::isfinite(dihedral_degrees) && dihedral_degrees >= 0.0 && dihedral_degrees <= 180.0,
                 "feature (dihedral) angle must be within [0, 180] degrees, got " << dihedral_degrees);
  const double cos_limit = std::cos(dihedral_degrees * M_PI / 180.0);
  std::vector<std::int32_t> out;
  for (std::size_t e = 0; e < mesh.edges.size(); ++e) {
    const std::int32_t count = mesh.edge_face_count[e];
    if (count > 2) {
      out.push_back(static_cast<std::int32_t>(e));
    } else if (count == 2) {
      const auto& f = mesh.edge_faces[e];
      const double c = mesh.face_normals.row(f[0]).dot(mesh.face_normals.row(f[1]));
      if (c < cos_limit) out.push_back(static_cast<std::int32_t>(e));
    }
  }
  return out;
}

double patch_feature_length(const SurfaceMesh& mesh, const std::vector<char>& is_feature,
                            const std::vector<std::int32_t>& patch_faces, const Eigen::Vector3d& mu, double delta) {
  std::vector<std::int32_t> seen;
  for (const std::int32_t f : patch_faces)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t e = mesh.face_edges(f, k);
      if (is_feature[static_cast<std::size_t>(e)]) seen.push_back(e);
    }
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  double total = 0.0;
  for (const std::int32_t e : seen) {
    const auto& uv = mesh.edges[static_cast<std::size_t>(e)];
    total += clipped_length(mesh.vertices.row(uv[0]).transpose().cast<double>(),
                            mesh.vertices.row(uv[1]).transpose().cast<double>(), mu, delta);
  }
  return total;
}

Eigen::VectorXd feature_density_weights(const Eigen::VectorXd& lengths) {
  const double top = lengths.size() > 0 ? lengths.maxCoeff() : 0.0;
  if (!(top > 0.0)) return Eigen::VectorXd::Ones(lengths.size());
  return (lengths / top).array().square().matrix();  // Eq. 3.5
}

}  // namespace infermod
