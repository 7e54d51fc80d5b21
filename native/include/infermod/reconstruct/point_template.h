#pragma once
// A template given as points (a scan of the object, whole or from one side, as PCL's tutorials
// and the UWA models give them): meshed into the surface Reconstruct analyzes. A one-sided scan
// becomes an open sheet; prepare_template closes its boundary loops for the solids.
#include "infermod/base/progress.h"
#include "infermod/geometry/mesh.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// Fewer points than this cannot describe a template's patches.
constexpr std::size_t kMinTemplatePoints = 200;

/// Meshes a point-cloud template: normals estimated (towards points.viewpoint when there is
/// one, else by propagation) when it has none, then mesh_from_samples (MLS, signed distance,
/// contouring). Returns the mesh in the points' units. Throws Error naming the template for
/// fewer than kMinTemplatePoints points or a cloud that gives no surface; Cancelled via progress.
Mesh mesh_point_template(const std::string& name, PointCloud points, Progress& progress = no_progress());

}  // namespace infermod
