#include "infermod/recognize/patch_descriptor.h"

#include "infermod/base/error.h"

namespace infermod {

Eigen::VectorXd normal_moments(const CanonicalFrame& frame, const PointsD& normals) {
  INFERMOD_CHECK(normals.rows() > 0, "normal moments of an empty patch");
  const PointsD n = normals * frame.rotation.transpose();  // rows in frame axes
  const double inv = 1.0 / static_cast<double>(n.rows());
  Eigen::VectorXd m(kNormalMomentCount);
  m.head<3>() = n.colwise().sum().transpose() * inv;
  m[3] = n.col(0).squaredNorm() * inv;
  m[4] = n.col(1).squaredNorm() * inv;
  m[5] = n.col(2).squaredNorm() * inv;
  m[6] = n.col(0).dot(n.col(1)) * inv;
  m[7] = n.col(0).dot(n.col(2)) * inv;
  m[8] = n.col(1).dot(n.col(2)) * inv;
  return m;
}

Eigen::VectorXd patch_descriptor(const Eigen::VectorXd& signature, const CanonicalFrame& frame, const PointsD& normals) {
  Eigen::VectorXd d(signature.size() + kNormalMomentCount);
  d << signature, normal_moments(frame, normals);
  return d;
}

}  // namespace infermod
