#pragma once
// Input checks shared by the surface algorithms: a surface needs at least a handful of oriented,
// finite samples spread in two directions.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "infermod/base/error.h"
#include "infermod/geometry/point_cloud.h"

namespace infermod::detail {

constexpr Eigen::Index kMinSurfaceSamples = 10;

/// Throws Error naming what and the first offending row; returns the normals scaled to unit length.
inline Points checked_unit_normals(const Points& samples, const Points& normals, const char* what) {
  INFERMOD_CHECK(samples.rows() >= kMinSurfaceSamples,
                 what << ": need at least " << kMinSurfaceSamples << " samples to define a surface, got " << samples.rows());
  INFERMOD_CHECK(normals.rows() == samples.rows(),
                 what << ": " << normals.rows() << " normals for " << samples.rows() << " samples (one per sample needed)");
  if (!samples.allFinite())
    for (Eigen::Index i = 0; i < samples.rows(); ++i)
      INFERMOD_CHECK(samples.row(i).allFinite(), what << ": sample " << i << " has a NaN or infinite coordinate");
  Points unit(normals.rows(), 3);
  for (Eigen::Index i = 0; i < normals.rows(); ++i) {
    INFERMOD_CHECK(normals.row(i).allFinite(), what << ": normal " << i << " is NaN or infinite");
    const float len = normals.row(i).norm();
    INFERMOD_CHECK(len > 1e-20f, what << ": normal " << i << " is zero (the surface algorithms need an oriented normal per sample)");
    unit.row(i) = normals.row(i) / len;
  }
  // All samples on one line (or one point) span no surface: the middle eigenvalue of their
  // covariance vanishes relative to the largest.
  Eigen::Vector3d mean = samples.cast<double>().colwise().mean().transpose();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    const Eigen::Vector3d d = samples.row(i).transpose().cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly).eigenvalues();
  INFERMOD_CHECK(ev(2) > 0.0 && ev(1) > 1e-10 * ev(2),
                 what << ": all " << samples.rows() << " samples lie on one line (or coincide); a surface needs samples spread in two directions");
  return unit;
}

}  // namespace infermod::detail
