#pragma once
// UniformSampleModel of Algorithm 1: area-weighted random placement followed by repulsion
// relaxation (App. A).
#include <cstdint>

#include "infermod/sampling/repulsion_relaxation.h"

namespace infermod {

struct UniformSamplingOptions {
  std::int32_t count = 0;  ///< number of samples; 0 = derived from spacing
  /// Target distance between neighboring samples (length) when count is 0: count is the mesh
  /// area over the area of one cell of a hexagonal packing at that spacing, (sqrt(3)/2) spacing^2.
  double spacing = 0.0;
  std::uint64_t seed = 1;        ///< seed of the random placement
  RelaxationOptions relaxation;  ///< App. A relaxation; iterations = 0 keeps the random samples
  std::int32_t max_count = 2000000;  ///< refuse more samples than this (a spacing far too small)
};

/// The sample count options ask for on mesh. Throws Error when neither count nor spacing is
/// positive, or the count would exceed max_count.
std::int32_t uniform_sample_count(const SurfaceMesh& mesh, const UniformSamplingOptions& options);

/// Evenly spread samples on the whole surface: sample_area_weighted, then relax_samples.
/// Throws Error as those do; Cancelled when progress asks.
SurfaceSamples uniform_sample_mesh(const SurfaceMesh& mesh, const UniformSamplingOptions& options,
                                   Progress& progress = no_progress());

}  // namespace infermod
