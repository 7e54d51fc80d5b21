#pragma once
// The descriptor recognition compares: the moment signature of Eq. 3.3 followed by the first
// and second moments of the patch's normals in the same canonical frame. The moment signature
// alone barely separates a flat disc from a gently curved or creased patch once both are
// normalized to unit extent (docs/reconstruct.md has the distances); the normals' spread tells
// a face from an edge from a corner directly.
// With normal_weight 0 the comparison is the dissertation's.
#include <Eigen/Core>

#include "infermod/priors/canonical_frame.h"

namespace infermod {

/// Number of normal moments appended to the signature: mean (3) and second moments
/// xx, yy, zz, xy, xz, yz (6).
constexpr int kNormalMomentCount = 9;

/// The normal moments of unit normals (#N by 3) expressed in frame's axes (rotation only).
Eigen::VectorXd normal_moments(const CanonicalFrame& frame, const PointsD& normals);

/// [signature; normal_moments]: the full descriptor of a patch.
Eigen::VectorXd patch_descriptor(const Eigen::VectorXd& signature, const CanonicalFrame& frame, const PointsD& normals);

}  // namespace infermod
