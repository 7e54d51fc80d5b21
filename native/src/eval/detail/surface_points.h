#pragma once
// Area-weighted samples of a mesh surface as float points (for distance metrics).
#include <cstdint>

#include "infermod/base/error.h"
#include "infermod/geometry/mesh.h"
#include "infermod/sampling/area_weighted_sampling.h"

namespace infermod::detail {

inline Points surface_points(const Mesh& mesh, int count, std::uint64_t seed, std::vector<std::int32_t>* faces = nullptr) {
  const SurfaceMesh sm = build_surface_mesh(mesh.vertices, mesh.faces);
  const SurfaceSamples s = sample_area_weighted(sm, count, seed);
  if (faces) *faces = s.faces;
  return s.positions.cast<float>();
}

}  // namespace infermod::detail
