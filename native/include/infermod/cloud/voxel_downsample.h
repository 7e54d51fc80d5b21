#pragma once
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// One point per occupied cube of side voxel_size (grid anchored at the bounding-box minimum):
/// the centroid of the points inside, with their averaged (renormalized) normal and averaged
/// color. Output order follows the first point of each voxel in input order (deterministic).
/// Throws Error when voxel_size is not positive and finite or the grid would overflow.
/// When voxel_of is given, it receives for every input point the index of the output point
/// that stands for it.
PointCloud voxel_downsample(const PointCloud& cloud, float voxel_size, Indices* voxel_of = nullptr);

}  // namespace infermod
