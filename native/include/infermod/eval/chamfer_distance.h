#pragma once
// Surface-to-surface distances between two meshes, from area-weighted samples.
#include <cstdint>

#include "infermod/geometry/mesh.h"

namespace infermod {

struct ChamferResult {
  double a_to_b = 0;      ///< mean distance from samples of a to the closest sample of b
  double b_to_a = 0;      ///< mean distance from samples of b to the closest sample of a
  double chamfer = 0;     ///< (a_to_b + b_to_a) / 2
  double hausdorff = 0;   ///< largest of the sampled closest-point distances, both ways
};

/// Symmetric Chamfer distance between the surfaces of a and b, each represented by `samples`
/// area-weighted random samples (App. A sampling, seeded). The sampled estimate is biased upward
/// by about half the sample spacing. Throws Error for empty meshes or samples < 10.
ChamferResult chamfer_distance(const Mesh& a, const Mesh& b, int samples = 20000, std::uint64_t seed = 1);

}  // namespace infermod
