#pragma once
// Quality of one surface mesh reconstructed for a whole scene (what Poisson or ball pivoting
// give: one mesh, not one per object), measured against the true posed templates.
#include <cstdint>
#include <vector>

#include "infermod/eval/mesh_quality.h"

namespace infermod {

struct SceneSurfaceOptions {
  int samples = 50000;            ///< area-weighted samples of the surface and (in total) of the true objects; >= 100
  double isolation = 0.9;         ///< a component isolates an object when this fraction of its samples is nearest that object
  double near = 0.05;             ///< a surface sample counts for an object when within near * its diameter
  std::uint64_t seed = 1;
};

struct SceneSurfaceMetrics {
  MeshTopology topology;
  std::size_t objects = 0;             ///< true objects
  std::size_t objects_separated = 0;   ///< objects isolated by a component holding most of their surface samples
  double accuracy = 0;                 ///< mean distance surface -> truth, % of the mean object diameter
  double completeness = 0;             ///< mean distance truth -> surface, % of the mean object diameter
  double chamfer = 0;                  ///< (accuracy + completeness) / 2, % of the mean object diameter
  double coverage = 0;                 ///< fraction of true surface samples within near * diameter of the surface
};

/// Measures surface against the true objects (meshes in scene coordinates). Surface samples
/// farther than near * diameter from every object (e.g. the ground) are left out of accuracy
/// and of the component assignment. Throws Error for empty meshes or options out of range.
SceneSurfaceMetrics scene_surface_metrics(const Mesh& surface, const std::vector<Mesh>& objects,
                                          const SceneSurfaceOptions& options = {});

}  // namespace infermod
