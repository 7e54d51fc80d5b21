#pragma once
// Volume shared by closed meshes that should not overlap (reconstructed or piled objects).
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/geometry/mesh.h"

namespace infermod {

struct OverlapPair {
  int a = 0, b = 0;     ///< mesh indices, a < b
  double volume = 0;    ///< volume inside both
};

struct InterpenetrationResult {
  double total = 0;                 ///< sum over pairs
  std::vector<OverlapPair> pairs;   ///< pairs with a positive shared volume, by (a, b)
};

/// Volume inside two closed meshes at once, for every pair whose bounding boxes overlap: vertical
/// columns on a grid of side cell_fraction * (the smaller of the two bounding-box diagonals) are
/// cast through each mesh with the Embree RayCaster, the inside intervals along each column are
/// found by crossing parity (an odd last crossing of an open mesh is dropped) and the lengths of
/// their intersection are summed times the column area. Exact along z, cell-sized in x and y.
/// Throws Error for invalid meshes or cell_fraction outside (0, 0.5]; Cancelled via progress.
InterpenetrationResult interpenetration_volume(const std::vector<Mesh>& meshes, double cell_fraction = 0.01,
                                               Progress& progress = no_progress());

/// The volume enclosed by a closed mesh (divergence theorem, accumulated in double), positive
/// for outward winding.
double enclosed_volume(const Mesh& mesh);

}  // namespace infermod
