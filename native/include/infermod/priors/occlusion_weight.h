#pragma once
// FindAmbientOcclusionProperty of Algorithm 1: the ambient-occlusion weight w_occl (Eq. 3.6).
#include "infermod/core/progress.h"
#include "infermod/sampling/surface_mesh.h"
#include "infermod/spatial/ray_caster.h"

namespace infermod {

struct OcclusionOptions {
  int rays = 256;          ///< Hammersley points on the bounding sphere (rays per sample)
  double tau_scale = 1.0;  ///< tau, the bounding sphere's radius, in units of half the bounding-box diagonal (>= 1)
  /// Ray origins sit this far off the surface along the sample's normal, in units of the
  /// bounding-box diagonal, so a ray does not hit the face it starts on.
  double offset = 1e-5;
};

/// Eq. 3.6: w_occl = sqrt(visible rays / all rays). Rays go from each sample (offset along its
/// unit normal) to each of options.rays Hammersley points on the sphere of radius tau around the
/// bounding-box centre; a ray is visible when no face of caster blocks the segment. Samples are
/// processed in parallel; progress is reported between blocks from the calling thread.
/// positions and normals are #S by 3. Throws Error for bad options or mismatched rows,
/// Cancelled when progress asks.
Eigen::VectorXd occlusion_weights(const RayCaster& caster, const SurfaceMesh& mesh, const PointsD& positions,
                                  const PointsD& normals, const OcclusionOptions& options,
                                  Progress& progress = no_progress());

}  // namespace infermod
