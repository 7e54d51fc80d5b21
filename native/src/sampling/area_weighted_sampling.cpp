#include "infermod/sampling/area_weighted_sampling.h"

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/base/random.h"

namespace infermod {

SurfaceSamples sample_area_weighted(const SurfaceMesh& mesh, std::int32_t count, std::uint64_t seed) {
  INFERMOD_CHECK(count >= 0, "sample count must be >= 0, got " << count);
  // Partial sums of the face areas: a uniform draw in [0, total) falls into face f with
  // probability area_f / total; upper_bound finds that face in O(log F).
  std::vector<double> partial(mesh.face_areas.size());
  double sum = 0.0;
  for (std::size_t f = 0; f < partial.size(); ++f) partial[f] = (sum += mesh.face_areas[f]);
  Rng rng(seed);
  SurfaceSamples out;
  out.positions.resize(count, 3);
  out.faces.resize(static_cast<std::size_t>(count));
  for (std::int32_t i = 0; i < count; ++i) {
    const double target = rng.uniform() * sum;
    auto it = std::upper_bound(partial.begin(), partial.end(), target);
    if (it == partial.end()) --it;
    // Skip back over zero-area faces that share the same partial sum (never chosen).
    auto f = static_cast<std::int32_t>(it - partial.begin());
    while (mesh.face_areas[static_cast<std::size_t>(f)] == 0.0 && f + 1 < mesh.face_count()) ++f;
    while (mesh.face_areas[static_cast<std::size_t>(f)] == 0.0 && f > 0) --f;
    // sqrt of the first coordinate makes the barycentric point uniform over the triangle.
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    const Eigen::Vector3d p = (1.0 - r1) * mesh.corner(f, 0) + r1 * (1.0 - r2) * mesh.corner(f, 1) + r1 * r2 * mesh.corner(f, 2);
    out.positions.row(i) = p.transpose();
    out.faces[static_cast<std::size_t>(i)] = f;
  }
  return out;
}

}  // namespace infermod
