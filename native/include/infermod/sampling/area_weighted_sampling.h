#pragma once
// Random placement of samples on a mesh surface with density proportional to area (App. A).
#include <cstdint>
#include <vector>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// Points on a mesh surface, each with the face it lies on.
struct SurfaceSamples {
  PointsD positions;                ///< #S by 3, on their faces
  std::vector<std::int32_t> faces;                                      ///< #S face indices

  std::int32_t size() const { return static_cast<std::int32_t>(faces.size()); }
};

/// count samples placed independently: a face is drawn with probability proportional to its
/// area by binary search over the partial sums of the face areas, then a point uniformly inside
/// it from random barycentric coordinates (App. A). Zero-area faces are never drawn. Seeded:
/// the same mesh, count and seed give the same samples.
/// Throws Error when count < 0.
SurfaceSamples sample_area_weighted(const SurfaceMesh& mesh, std::int32_t count, std::uint64_t seed);

}  // namespace infermod
