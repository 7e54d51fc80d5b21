#pragma once
// The project's one orientation policy for clouds without normals: PCA normals, then towards
// the scanner when the file recorded where it stood, else by MST propagation.
#include <string>

#include "infermod/cloud/estimate_normals.h"
#include "infermod/cloud/orient_normals.h"

namespace infermod {

/// How estimated normals were given their sign.
enum class NormalOrientation { Viewpoint, Propagation };

const char* to_string(NormalOrientation o);

/// Sets cloud.normals: estimate_normals with k neighbors, oriented towards cloud.viewpoint
/// when present (a PCD VIEWPOINT), else by orient_normals_by_propagation. Returns which.
/// Throws Error for fewer than 3 points; Cancelled via progress.
NormalOrientation estimate_oriented_normals(PointCloud& cloud, int k = 16, Progress& progress = no_progress());

}  // namespace infermod
