#pragma once
// ConstructShapePrior of Algorithm 1: the faces of a template inside a support region (Eq. 3.1).
#include <cstdint>
#include <memory>
#include <vector>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// Finds, for sample points on one mesh, the faces of Eq. 3.1:
///   p = { faces F | F meets the sphere of radius delta around mu, angle(n_F, n_mu) <= alpha }.
/// A face belongs when its nearest point to mu is within delta (so a large face that crosses the
/// sphere counts even when none of its vertices is inside, e.g. a cube's face center); zero-area
/// faces never belong. Faces are found through a kd-tree over face centroids; faces larger than
/// delta are tested directly. The object keeps a reference to mesh.
class PatchExtractor {
 public:
  /// Throws Error unless delta > 0 and 0 <= alpha_degrees <= 180.
  PatchExtractor(const SurfaceMesh& mesh, double delta, double alpha_degrees);
  ~PatchExtractor();
  PatchExtractor(PatchExtractor&&) noexcept;

  /// Sorted indices of the patch faces around center mu with unit normal n_mu. Thread-safe.
  std::vector<std::int32_t> extract(const Eigen::Vector3d& mu, const Eigen::Vector3d& n_mu) const;

  double delta() const { return delta_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double delta_;
};

}  // namespace infermod
