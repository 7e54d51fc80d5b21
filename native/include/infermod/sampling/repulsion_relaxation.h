#pragma once
// Turk's repulsion relaxation of surface samples (App. A, Algorithm 10, Eqs. A.1-A.2).
#include <cstdint>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/sampling/area_weighted_sampling.h"

namespace infermod {

struct RelaxationOptions {
  int iterations = 20;    ///< k of Algorithm 10: passes of force computation and movement; 0 = no relaxation
  double step = 0.15;     ///< Eq. A.2's k, in units of the repulsion radius per unit of summed force
  double max_move = 0.5;  ///< cap on one pass's displacement, in units of the repulsion radius
  /// Repulsion radius r (length); 0 = Eq. A.1, r = 2 sqrt(area / n) with area the surface area
  /// of the sampled region (the whole mesh unless region_area is given).
  double radius = 0.0;
  double region_area = 0.0;  ///< area of the sampled region; 0 = the whole mesh
};

/// Optional restriction of the relaxation to part of the surface (patch sub-sampling, App. A).
struct RelaxationRegion {
  /// Sorted faces the samples may walk into; null = every face.
  const std::vector<std::int32_t>* faces = nullptr;
  /// When sphere_radius > 0, samples are kept inside this sphere: a sample pushed out is snapped
  /// to the nearest point of its face's plane inside the sphere, clamped to the face; if that is
  /// still outside, the move is undone.
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();
  double sphere_radius = 0.0;
};

/// Relaxes samples in place (App. A, Algorithm 10): in each iteration every sample gathers the
/// samples within r, maps them into the plane of its face (kept when on the same face, rotated
/// about the shared edge for an adjacent face, else rotated about the face's nearest edge), and
/// sums repulsive forces falling off linearly to zero at r; then every sample moves by
/// step * r * force (Eq. A.2) in its face's plane and is walked back onto the surface across
/// edges (rotated about each crossed edge into the next face); at a boundary edge it stops on
/// the edge. Forces are computed in parallel for large sample sets; the result does not depend on
/// the thread count. Progress is reported per iteration from the calling thread.
/// Throws Error for options out of range, Cancelled when progress asks.
void relax_samples(const SurfaceMesh& mesh, SurfaceSamples& samples, const RelaxationOptions& options,
                   const RelaxationRegion& region = {}, Progress& progress = no_progress());

}  // namespace infermod
