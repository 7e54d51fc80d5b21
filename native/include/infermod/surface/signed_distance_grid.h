#pragma once
// Signed distance to a surface given by dense oriented points on it, sampled into a sparse
// narrow-band voxel grid (OpenVDB, hidden behind a PImpl).
#include <memory>

#include "infermod/base/progress.h"
#include "infermod/geometry/bounds.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct SignedDistanceOptions {
  float voxel_size = 0.0f;     ///< voxel edge (a length); 0 = voxel_factor x sample spacing of the points
  float voxel_factor = 1.5f;   ///< used when voxel_size == 0
  int band_width = 1;          ///< voxels kept on each side (per axis) of every voxel holding a point; >= 1
  int neighbors = 8;          ///< surface points blended into each voxel's distance; >= 1
  float kernel_width = 0.0f;   ///< width of the blending Gaussian (a length); 0 = the sample spacing
};

/// A narrow-band signed distance field: negative inside, positive outside, clamped to +-band()
/// (band_width + 1 voxels), which is also its value beyond the band. Move-only; the grid itself stays behind the PImpl.
class SignedDistanceGrid {
 public:
  struct Impl;
  explicit SignedDistanceGrid(std::unique_ptr<Impl> impl);
  ~SignedDistanceGrid();
  SignedDistanceGrid(SignedDistanceGrid&&) noexcept;
  SignedDistanceGrid& operator=(SignedDistanceGrid&&) noexcept;

  float voxel_size() const;
  /// The clamp value, a length: (band_width + 1) * voxel_size.
  float band() const;
  std::size_t active_voxel_count() const;
  /// Bounding box of the active voxels' centers.
  AxisAlignedBox active_bounds() const;
  /// Trilinearly interpolated value at a world position (+-band() far from the surface).
  float value(const Eigen::Vector3f& position) const;

  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Samples the signed distance to the surface through points (#P by 3, e.g. the output of
/// mls_project) with unit outward normals (#P by 3) into the voxels within band_width voxels (per
/// axis) of a voxel holding a point; one layer each side suffices for contouring, since every
/// edge the surface crosses is within a voxel of a point when the points are denser than voxels. A voxel's value blends the distances to the tangent planes of its nearest points,
/// (v - q_j) . n_j, with Gaussian weights of their distance; the sign therefore comes from the
/// oriented normals. Voxels beyond the band take the sign of the region they lie in (inside or
/// outside), found by flood filling from the band. Threaded (TBB), deterministic.
/// Throws Error for fewer than 10 points, mismatched arrays, NaN, zero normals, options out of
/// range, or a grid that would exceed 2^31 voxels per axis; Cancelled via progress.
SignedDistanceGrid signed_distance_grid(const Points& points, const Points& normals,
                                        const SignedDistanceOptions& options = {},
                                        Progress& progress = no_progress());

}  // namespace infermod
