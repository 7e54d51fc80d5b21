#pragma once
// FindAmbientOcclusionProperty of Algorithm 1: the ambient-occlusion weight w_occl (Eq. 3.6).
#include "infermod/base/progress.h"
#include "infermod/sampling/surface_mesh.h"
#include "infermod/spatial/ray_caster.h"

namespace infermod {

struct OcclusionOptions {
  int rays = 256;          ///< Hammersley points on the bounding sphere (rays per sample)
  double tau_scale = 1.0;  ///< tau, the bounding sphere's radius, in units of half the bounding-box diagonal (>= 1)
  /// Rays start at the sample and ignore hits nearer than this (in units of the bounding-box
  /// diagonal), so a ray does not hit the face it starts on.
  double t_near = 1e-5;
};

/// Eq. 3.6: w_occl = sqrt(visible rays / all rays). Rays go from each sample to each of
/// options.rays Hammersley points on the sphere of radius tau around the bounding-box center; a
/// ray is visible when no face of caster blocks the segment beyond t_near. The result does not
/// depend on which way the faces are wound: on a closed surface the rays that leave through the
/// sample's own face hit the far side from within; on an open sheet they leave freely, as the
/// sheet is seen from both sides. Samples are processed in parallel; progress is reported
/// between blocks from the calling thread. positions is #S by 3.
/// Throws Error for bad options, Cancelled when progress asks.
Eigen::VectorXd occlusion_weights(const RayCaster& caster, const SurfaceMesh& mesh, const PointsD& positions,
                                  const OcclusionOptions& options, Progress& progress = no_progress());

}  // namespace infermod
