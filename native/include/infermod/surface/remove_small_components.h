#pragma once
// Dropping the small connected pieces of a closed mesh: interior bubbles and loose fragments.
#include "infermod/geometry/mesh.h"

namespace infermod {

struct ComponentRemovalResult {
  std::size_t components = 0;  ///< connected components (by shared vertices) found
  std::size_t removed = 0;     ///< components dropped
};

/// Removes every connected component whose enclosed volume |V| (divergence theorem, so an
/// inward-facing bubble counts by its magnitude) is below min_volume_fraction times the largest
/// component's |V|, then drops unreferenced vertices (vertex_normals follow). The order of the
/// kept faces and vertices is preserved. Throws Error when min_volume_fraction is outside [0, 1]
/// or the mesh is invalid.
ComponentRemovalResult remove_small_components(Mesh& mesh, double min_volume_fraction);

/// Signed volume enclosed by a mesh (positive when its faces wind counter-clockwise seen from
/// outside), accumulated in double.
double signed_volume(const Mesh& mesh);

}  // namespace infermod
