#pragma once
// The typical distance between neighboring samples of a surface, from which the surface
// algorithms derive their default lengths (MLS kernel width, voxel size).
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// Side of the square each sample covers on the surface it samples: for every sample (at most
/// 20,000 of them, evenly strided, so the cost is bounded) r_k is the distance to its k-th
/// nearest other sample; k samples then fill a disc of radius r_k, so the spacing is
/// median(r_k) * sqrt(pi / k). For a uniform sampling of area A by n points this is sqrt(A / n).
/// Throws Error for fewer than k + 1 points, k < 1, non-finite coordinates, or when the median
/// distance is 0 (most samples duplicated).
float sample_spacing(const Points& samples, int k = 8);

}  // namespace infermod
