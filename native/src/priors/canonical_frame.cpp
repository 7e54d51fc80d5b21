#include "infermod/priors/canonical_frame.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

Eigen::Matrix4d CanonicalFrame::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = -scale * (rotation * center);
  return m;
}

CanonicalFrame canonical_frame(const PointsD& points) {
  INFERMOD_CHECK(points.rows() > 0, "canonical frame of an empty point set");
  CanonicalFrame frame;
  const double n = static_cast<double>(points.rows());
  frame.center = points.colwise().sum().transpose() / n;
  const PointsD centered = points.rowwise() - frame.center.transpose();
  const Eigen::Matrix3d covariance = centered.transpose() * centered / n;
  if (covariance.trace() <= 0.0) return frame;  // one point, possibly repeated

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  // Eigen sorts ascending; the frame wants the largest spread first.
  Eigen::Matrix3d axes;
  for (int k = 0; k < 3; ++k) {
    axes.row(k) = eig.eigenvectors().col(2 - k).transpose();
    frame.variances[k] = std::max(0.0, eig.eigenvalues()[2 - k]);
  }
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXd y = centered * axes.row(k).transpose();
    const double skew = y.array().cube().mean();
    const double sigma = std::sqrt(frame.variances[k]);
    double sign = 1.0;
    if (std::abs(skew) > 1e-6 * sigma * sigma * sigma) {
      sign = skew > 0.0 ? 1.0 : -1.0;
    } else {
      Eigen::Index far = 0;
      for (Eigen::Index i = 1; i < y.size(); ++i)
        if (std::abs(y[i]) > std::abs(y[far])) far = i;
      sign = y[far] >= 0.0 ? 1.0 : -1.0;
    }
    axes.row(k) *= sign;
  }
  axes.row(2) = axes.row(0).cross(axes.row(1)).normalized();
  frame.rotation = axes;

  const double extent = (centered * axes.row(0).transpose()).cwiseAbs().maxCoeff();
  frame.scale = extent > 0.0 ? 1.0 / extent : 1.0;
  return frame;
}

PointsD apply_frame(const CanonicalFrame& frame, const PointsD& points) {
  const Eigen::Matrix3d m = frame.scale * frame.rotation;
  return ((points.rowwise() - frame.center.transpose()) * m.transpose());
}

}  // namespace infermod
