#include "infermod/priors/patch_extraction.h"

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/sampling/surface_walk.h"

namespace infermod {

struct PatchExtractor::Impl {
  const SurfaceMesh& mesh;
  double cos_alpha;
  std::vector<std::int32_t> small_faces;  // faces in the tree, by tree index
  std::vector<std::int32_t> large_faces;  // faces reaching farther than delta from their centroid
  double small_reach = 0.0;               // the largest centroid-to-corner distance of small faces
  std::unique_ptr<KdTree> tree;

  Impl(const SurfaceMesh& m, double delta, double alpha) : mesh(m), cos_alpha(std::cos(alpha)) {
    const std::int32_t nf = m.face_count();
    Points centroids(nf, 3);
    Eigen::Index rows = 0;
    for (std::int32_t f = 0; f < nf; ++f) {
      if (m.face_areas[static_cast<std::size_t>(f)] == 0.0) continue;
      const Eigen::Vector3d c = (m.corner(f, 0) + m.corner(f, 1) + m.corner(f, 2)) / 3.0;
      double reach = 0.0;
      for (int k = 0; k < 3; ++k) reach = std::max(reach, (m.corner(f, k) - c).norm());
      if (reach > delta) {
        large_faces.push_back(f);
        continue;
      }
      small_reach = std::max(small_reach, reach);
      centroids.row(rows++) = c.cast<float>().transpose();
      small_faces.push_back(f);
    }
    if (rows > 0) tree = std::make_unique<KdTree>(Points(centroids.topRows(rows)));
  }
};

PatchExtractor::PatchExtractor(const SurfaceMesh& mesh, double delta, double alpha_degrees) : delta_(delta) {
  INFERMOD_CHECK(std::isfinite(delta) && delta > 0.0, "support radius delta must be > 0, got " << delta);
  INFERMOD_CHECK(std::isfinite(alpha_degrees) && alpha_degrees >= 0.0 && alpha_degrees <= 180.0,
                 "support angle alpha must be within [0, 180] degrees, got " << alpha_degrees);
  impl_ = std::make_unique<Impl>(mesh, delta, alpha_degrees * M_PI / 180.0);
}

PatchExtractor::~PatchExtractor() = default;
PatchExtractor::PatchExtractor(PatchExtractor&&) noexcept = default;

std::vector<std::int32_t> PatchExtractor::extract(const Eigen::Vector3d& mu, const Eigen::Vector3d& n_mu) const {
  const Impl& d = *impl_;
  const double delta_sq = delta_ * delta_;
  std::vector<std::int32_t> out;
  auto consider = [&](std::int32_t f) {
    // Eq. 3.1: normal deviation at most alpha (a small tolerance keeps alpha = 90 deg exact) ...
    const Eigen::Vector3d n = d.mesh.face_normals.row(f).transpose();
    if (n.dot(n_mu) < d.cos_alpha - 1e-12) return;
    // ... and the face reaches into the support sphere.
    if ((closest_point_on_face(d.mesh, f, mu) - mu).squaredNorm() <= delta_sq) out.push_back(f);
  };
  if (d.tree) {
    // A small face meeting the sphere has its centroid within delta + its reach of mu.
    const float radius = static_cast<float>((delta_ + d.small_reach) * (1.0 + 1e-6));
    for (const std::int32_t k : d.tree->radius(mu.cast<float>(), radius)) consider(d.small_faces[static_cast<std::size_t>(k)]);
  }
  for (const std::int32_t f : d.large_faces) consider(f);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace infermod
