#pragma once
// UniformSubsamplePatch of Algorithm 1: even sub-samples of a patch, kept inside its support
// sphere (Ch. III B.1, App. A).
#include <cstdint>
#include <vector>

#include "infermod/sampling/repulsion_relaxation.h"

namespace infermod {

struct PatchSubsamplingOptions {
  std::int32_t count = 100;  ///< sub-samples per patch (N of Eq. 3.2)
  int iterations = 10;       ///< relaxation passes (App. A); 0 = random sub-samples
  double step = 0.15;        ///< relaxation step, as RelaxationOptions::step
  int max_attempts = 200;    ///< random draws per wanted sub-sample before giving up on filling the count
};

/// count points uniformly distributed over the part of the patch faces inside the sphere
/// (center mu, radius delta), then relaxed on those faces (they do not walk off the patch, and
/// are snapped back into the sphere; App. A). Placement is exact rejection sampling: each face
/// proposes either itself or the disk its plane cuts from the sphere, whichever is smaller.
/// When the patch is so thin that max_attempts * count draws do not fill the count, the patch
/// gets the sub-samples found (at least mu itself, which must lie on a patch face). Seeded.
/// Throws Error for count < 1 or an empty face list.
SurfaceSamples subsample_patch(const SurfaceMesh& mesh, const std::vector<std::int32_t>& patch_faces,
                               const Eigen::Vector3d& mu, std::int32_t mu_face, double delta,
                               const PatchSubsamplingOptions& options, std::uint64_t seed);

}  // namespace infermod
