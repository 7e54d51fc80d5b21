#pragma once
// NormalizePatch of Algorithm 1: the canonical frame T_p->n of a point set (Elad et al. [101],
// Ch. III B.1 "Signatures").
#include <Eigen/Core>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// The similarity T_p->n taking a patch to its canonical position: x_n = scale * R (x - center).
struct CanonicalFrame {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();       ///< center of mass of the points
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< rows: principal axes, largest spread first; det = +1
  double scale = 1.0;                                      ///< 1 / largest |coordinate| along the first axis
  Eigen::Vector3d variances = Eigen::Vector3d::Zero();     ///< spread along each axis (eigenvalues, before scaling)

  /// x_n = scale * rotation * (x - center).
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (rotation * (x - center)); }
  /// The inverse, T_n->p.
  Eigen::Vector3d unapply(const Eigen::Vector3d& y) const { return center + rotation.transpose() * (y / scale); }
  /// T_p->n as a 4x4 homogeneous matrix (its 3x3 block is scale * rotation).
  Eigen::Matrix4d matrix() const;
};

/// The canonical frame of points (Elad et al.): center of mass to the origin; principal axes
/// (eigenvectors of the covariance, largest eigenvalue first) to x, y, z; the largest extent
/// along the first axis scaled to 1.
/// Sign rule (deterministic, and follows the points under any rotation): the first and second
/// axes point towards the side with the positive third moment (skew) of the coordinates along
/// them; when that skew is negligible (|skew| <= 1e-6 sigma^3, a symmetric spread), towards the
/// farthest point along the axis, ties broken by the lower point index. The third axis is the
/// cross product of the first two, so the frame is a rotation, never a reflection.
/// For fewer than two distinct points the rotation is the identity and the scale 1.
/// Throws Error when points is empty.
CanonicalFrame canonical_frame(const PointsD& points);

/// points mapped by frame (the normalized sub-samples whose moments form the signature).
PointsD apply_frame(const CanonicalFrame& frame, const PointsD& points);

}  // namespace infermod
