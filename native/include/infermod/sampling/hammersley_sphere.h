#pragma once
// Low-discrepancy directions on the unit sphere (the ambient-occlusion rays of Eq. 3.6).
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// count Hammersley points on the unit sphere: point i has height z = 1 - (2 i + 1) / count
/// (equal-area bands) and azimuth 2 pi times the base-2 radical inverse of i. Deterministic.
/// Returns #count by 3 unit vectors. Throws Error when count < 1.
Points hammersley_sphere(int count);

}  // namespace infermod
