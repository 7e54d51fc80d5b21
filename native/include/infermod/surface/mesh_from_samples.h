#pragma once
// The solid-surface pipeline (dissertation Ch. III B.3.a): oriented samples covering an
// object's whole boundary -> MLS projection (App. B) -> narrow-band signed distance grid ->
// closed triangle mesh.
#include "infermod/base/progress.h"
#include "infermod/geometry/mesh.h"
#include "infermod/surface/mls_project.h"
#include "infermod/surface/signed_distance_grid.h"

namespace infermod {

struct MeshFromSamplesOptions {
  MlsOptions mls;                         ///< the projection (kernel width h, c, iterations)
  SignedDistanceOptions grid;             ///< voxel size (0 = 1.5 x sample spacing), band
  bool project = true;                    ///< false: the samples already lie on the surface
  float adaptivity = 0.0f;                ///< OpenVDB volume-to-mesh adaptivity in [0, 1]; 0 = uniform, higher merges flat regions
  double min_component_volume_fraction = 0.01;  ///< drop components enclosing less than this fraction of the largest; 0 keeps all
};

struct MeshFromSamplesResult {
  Mesh mesh;                              ///< closed triangle mesh, counter-clockwise seen from outside
  float h = 0.0f;                         ///< MLS kernel width used (0 when project is false)
  float spacing = 0.0f;                   ///< sample spacing measured
  float voxel_size = 0.0f;                ///< voxel size used
  std::size_t active_voxels = 0;          ///< voxels in the narrow band
  std::size_t components = 0;             ///< connected components before clean-up
  std::size_t components_removed = 0;     ///< small components dropped
  double projection_seconds = 0;          ///< per-stage wall times
  double grid_seconds = 0;
  double meshing_seconds = 0;
  double cleanup_seconds = 0;
  double total_seconds = 0;
};

/// Reconstructs a closed, manifold, outward-oriented triangle mesh from oriented samples of a
/// whole object boundary: mls_project (Eqs. B.7-B.10) smooths the samples onto the MLS surface,
/// signed_distance_grid samples the signed distance to it into a narrow band, OpenVDB's
/// volume-to-mesh contours the zero level (quads split along their shorter diagonal), and
/// remove_small_components drops interior bubbles and loose fragments.
/// samples, normals: #P by 3 (normals oriented outward). Threaded (TBB), deterministic.
/// Throws Error for degenerate input (fewer than 10 samples, mismatched arrays, NaN, zero
/// normals, collinear samples), options out of range, or an empty result; Cancelled via progress.
MeshFromSamplesResult mesh_from_samples(const Points& samples, const Points& normals,
                                        const MeshFromSamplesOptions& options = {},
                                        Progress& progress = no_progress());

}  // namespace infermod
