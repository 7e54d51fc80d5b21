#include "infermod/sampling/uniform_sampling.h"

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

std::int32_t uniform_sample_count(const SurfaceMesh& mesh, const UniformSamplingOptions& options) {
  INFERMOD_CHECK(options.count >= 0, "sample count must be >= 0, got " << options.count);
  if (options.count > 0) {
    INFERMOD_CHECK(options.count <= options.max_count,
                   "sample count " << options.count << " exceeds the limit of " << options.max_count);
    return options.count;
  }
  INFERMOD_CHECK(std::isfinite(options.spacing) && options.spacing > 0.0,
                 "give a sample count or a positive sample spacing (got count 0, spacing " << options.spacing << ")");
  const double cell = 0.5 * std::sqrt(3.0) * options.spacing * options.spacing;
  const double wanted = std::ceil(mesh.total_area / cell);
  INFERMOD_CHECK(wanted <= options.max_count, "sample spacing " << options.spacing << " asks for " << wanted
                                                                << " samples, more than the limit of " << options.max_count);
  return static_cast<std::int32_t>(std::max(1.0, wanted));
}

SurfaceSamples uniform_sample_mesh(const SurfaceMesh& mesh, const UniformSamplingOptions& options, Progress& progress) {
  const std::int32_t n = uniform_sample_count(mesh, options);
  SurfaceSamples samples = sample_area_weighted(mesh, n, options.seed);
  relax_samples(mesh, samples, options.relaxation, {}, progress);
  return samples;
}

}  // namespace infermod
