#pragma once
// A similarity transform x -> s R x + t: how a template patch (or a whole template) sits in the
// cloud. Eq. 3.10's T_{n->c} T_{p->n} is one of these.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

struct Similarity {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (rotation * x) + translation; }
  Eigen::Vector3d apply_normal(const Eigen::Vector3d& n) const { return rotation * n; }
  Eigen::Vector3d unapply(const Eigen::Vector3d& y) const { return rotation.transpose() * (y - translation) / scale; }
  /// this after other: x -> this(other(x)).
  Similarity compose(const Similarity& other) const {
    return {scale * other.scale, rotation * other.rotation, scale * (rotation * other.translation) + translation};
  }
  Similarity inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {1.0 / scale, rt, -(rt * translation) / scale};
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = scale * rotation;
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
};

/// Rows of points (#P by 3) mapped by t.
PointsD apply_similarity(const Similarity& t, const PointsD& points);
/// Rows of unit normals rotated by t.
PointsD rotate_normals(const Similarity& t, const PointsD& normals);

/// Least-squares similarity (Umeyama 1991) taking source rows onto target rows with optional
/// per-row weights (empty = all 1): minimizes sum w_i |s R x_i + t - y_i|^2. With
/// estimate_scale false the scale is fixed at fixed_scale. A reflection is never returned.
/// Throws Error for fewer than 3 rows, mismatched sizes or a zero total weight.
Similarity fit_similarity(const PointsD& source, const PointsD& target, const Eigen::VectorXd& weights = {},
                          bool estimate_scale = true, double fixed_scale = 1.0);

/// Angle in degrees between the rotations of a and b.
double rotation_angle_degrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace infermod
