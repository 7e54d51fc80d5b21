#pragma once
// Giving unoriented normals a consistent sign.
#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// Flips each normal so it points towards viewpoint (the scanner): n . (viewpoint - p) >= 0.
Points orient_normals_towards(const Points& positions, const Points& normals,
                              const Eigen::Vector3f& viewpoint);

/// Flips each normal to agree with the sum of the given oriented normals of its k nearest
/// points: re-estimated normals (over a wider neighborhood, say) keep the sign the old ones had
/// on the whole, even where noise had turned single old normals the wrong way.
Points orient_normals_like(const Points& positions, const Points& normals, const Points& oriented, int k = 16);

struct NormalPropagationOptions {
  int k = 16;  ///< neighbors per point in the propagation graph
};

/// Consistent orientation without a viewpoint (Hoppe et al. 1992): a minimum spanning tree of the
/// k-nearest-neighbor graph weighted by 1 - |n_i . n_j| is walked from a seed whose normal is
/// made to point away from the centroid (the seed is the point farthest from it), flipping each
/// child to agree with its parent. Every connected component gets its own seed, so a closed
/// scan ends up pointing outward. Throws Error on mismatched sizes; Cancelled via progress.
Points orient_normals_by_propagation(const Points& positions, const Points& normals,
                                     const NormalPropagationOptions& options = {},
                                     Progress& progress = no_progress());

}  // namespace infermod
