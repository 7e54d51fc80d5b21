#include "infermod/recognize/similarity.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

PointsD apply_similarity(const Similarity& t, const PointsD& points) {
  PointsD out = (points * (t.scale * t.rotation).transpose()).rowwise() + t.translation.transpose();
  return out;
}

PointsD rotate_normals(const Similarity& t, const PointsD& normals) { return normals * t.rotation.transpose(); }

Similarity fit_similarity(const PointsD& source, const PointsD& target, const Eigen::VectorXd& weights,
                          bool estimate_scale, double fixed_scale) {
  INFERMOD_CHECK(source.rows() == target.rows(), "fit_similarity: " << source.rows() << " source rows but "
                                                                     << target.rows() << " target rows");
  INFERMOD_CHECK(source.rows() >= 3, "fit_similarity needs at least 3 correspondences, got " << source.rows());
  INFERMOD_CHECK(weights.size() == 0 || weights.size() == source.rows(), "fit_similarity: weights do not match the rows");
  const Eigen::VectorXd w = weights.size() ? weights : Eigen::VectorXd::Ones(source.rows());
  const double total = w.sum();
  INFERMOD_CHECK(total > 0.0, "fit_similarity: the weights sum to zero");
  const Eigen::Vector3d mx = (source.transpose() * w) / total;
  const Eigen::Vector3d my = (target.transpose() * w) / total;
  const PointsD xc = source.rowwise() - mx.transpose();
  const PointsD yc = target.rowwise() - my.transpose();
  const Eigen::Matrix3d cov = (yc.transpose() * w.asDiagonal() * xc) / total;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  Similarity out;
  out.rotation = svd.matrixU() * d * svd.matrixV().transpose();
  if (estimate_scale) {
    const double var_x = (xc.rowwise().squaredNorm().transpose() * w)(0) / total;
    out.scale = var_x > 0.0 ? (svd.singularValues().asDiagonal() * d).trace() / var_x : 1.0;
    if (!(out.scale > 0.0)) out.scale = 1.0;
  } else {
    out.scale = fixed_scale;
  }
  out.translation = my - out.scale * (out.rotation * mx);
  return out;
}

double rotation_angle_degrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / 3.14159265358979323846;
}

}  // namespace infermod
