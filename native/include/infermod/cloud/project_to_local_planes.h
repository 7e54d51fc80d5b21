#pragma once
// Position denoising by one step of plane projection: each point moves along its normal onto
// the plane through the mean of its neighbors. Noise across the surface averages out over
// the neighborhood; a curved surface shrinks by about radius^2 / (4 curvature radius).
#include "infermod/base/progress.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// Positions projected onto their local planes: for point i, with n_i its unit normal and m_i
/// the mean of the points within radius (at most max_neighbors of them, the nearest, so that a
/// noise-wide radius on a cloud denser than a surface stays bounded work), p_i - ((p_i - m_i) . n_i) n_i.
/// Threaded, deterministic. Throws Error for mismatched sizes, non-finite input, radius <= 0 or
/// max_neighbors < 1; Cancelled via progress (polled between chunks of points).
Points project_to_local_planes(const Points& positions, const Points& normals, double radius, int max_neighbors = 1024,
                               Progress& progress = no_progress());

}  // namespace infermod
