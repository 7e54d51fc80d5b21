#include "infermod/eval/pose_error.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The two poses' linear parts A and the images of the symmetry center c, with the points as
// y = x - c: the pairs found(c + S y), truth(c + y) of every error below.
struct PosePair {
  Eigen::Matrix3d af, at;
  Eigen::Vector3d found_center, true_center;
  PointsD y;
};

PosePair pose_pair(const PointsD& points, const Pose& found, const Pose& truth, const Symmetries& s) {
  INFERMOD_CHECK(points.rows() > 0, "pose error: no model points");
  PosePair p;
  p.af = found.topLeftCorner<3, 3>();
  p.at = truth.topLeftCorner<3, 3>();
  p.found_center = p.af * s.center + found.topRightCorner<3, 1>();
  p.true_center = p.at * s.center + truth.topRightCorner<3, 1>();
  p.y = points.rowwise() - s.center.transpose();
  return p;
}

// found(c + S y) - truth(c + y) = (A_f S - A_t) y + (found(c) - truth(c)): one 3x3 product per
// symmetry, then a pass over the points.
struct Difference {
  PosePair p;
  Eigen::Vector3d offset;
  bool max = false;

  double operator()(const Eigen::Matrix3d& s) const {
    const Eigen::Matrix3d m = p.af * s - p.at;
    double acc = 0;
    for (Eigen::Index i = 0; i < p.y.rows(); ++i) {
      const double d = (m * p.y.row(i).transpose() + offset).norm();
      acc = max ? std::max(acc, d) : acc + d;
    }
    return max ? acc : acc / static_cast<double>(p.y.rows());
  }
};

// The same pairs seen through a camera: pixel distances, the largest over the points.
struct ProjectedDifference {
  PosePair p;
  PinholeCamera camera;

  Eigen::Vector2d pixel(const Eigen::Vector3d& x) const {
    return {camera.fx * x.x() / x.z() + camera.cx, camera.fy * x.y() / x.z() + camera.cy};
  }

  double operator()(const Eigen::Matrix3d& s) const {
    const Eigen::Matrix3d m = p.af * s;
    double worst = 0;
    for (Eigen::Index i = 0; i < p.y.rows(); ++i) {
      const Eigen::Vector3d v = p.y.row(i).transpose();
      const Eigen::Vector3d a = m * v + p.found_center, b = p.at * v + p.true_center;
      if (a.z() <= 0 || b.z() <= 0) return HUGE_VAL;  // a symmetric twin behind the camera
      worst = std::max(worst, (pixel(a) - pixel(b)).norm());
    }
    return worst;
  }
};

template <typename Error>
double minimize(const Error& f, const Symmetries& s, const Pose& found, const Pose& truth, const PoseErrorOptions& o) {
  INFERMOD_CHECK(o.angle_steps >= 8, "pose error: angle_steps must be >= 8, got " << o.angle_steps);
  if (s.spherical) {
    // Every rotation is a symmetry: the one aligning the orientations.
    const PoseParts pf = decompose_pose(found, "found pose"), pt = decompose_pose(truth, "true pose");
    return std::min(f(Eigen::Matrix3d::Identity()), f(pf.rotation.transpose() * pt.rotation));
  }
  double best = HUGE_VAL;
  for (const auto& d : s.discrete.empty() ? std::vector<Eigen::Matrix3d>{Eigen::Matrix3d::Identity()} : s.discrete) {
    if (!s.continuous) {
      best = std::min(best, f(d));
      continue;
    }
    const auto at = [&](double a) { return f(d * Eigen::AngleAxisd(a, s.axis).toRotationMatrix()); };
    const double step = 2 * kPi / o.angle_steps;
    int arg = 0;
    double low = HUGE_VAL;
    for (int i = 0; i < o.angle_steps; ++i) {
      const double e = at(i * step);
      if (e < low) low = e, arg = i;
    }
    // The error is smooth in the angle; golden-section search within one step of the best sample.
    double lo = (arg - 1) * step, hi = (arg + 1) * step;
    const double g = (std::sqrt(5.0) - 1) / 2;
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo), fa = at(a), fb = at(b);
    for (int it = 0; it < 40; ++it) {
      if (fa < fb) hi = b, b = a, fb = fa, a = hi - g * (hi - lo), fa = at(a);
      else lo = a, a = b, fa = fb, b = lo + g * (hi - lo), fb = at(b);
    }
    best = std::min({best, low, fa, fb});
  }
  return best;
}

Difference difference(const PointsD& points, const Pose& found, const Pose& truth, const Symmetries& s, bool max) {
  Difference f{pose_pair(points, found, truth, s), Eigen::Vector3d::Zero(), max};
  f.offset = f.p.found_center - f.p.true_center;
  return f;
}

}  // namespace

double symmetric_add(const PointsD& points, const Pose& found, const Pose& truth, const Symmetries& s,
                     const PoseErrorOptions& o) {
  return minimize(difference(points, found, truth, s, false), s, found, truth, o);
}

double mssd(const PointsD& vertices, const Pose& found, const Pose& truth, const Symmetries& s, const PoseErrorOptions& o) {
  return minimize(difference(vertices, found, truth, s, true), s, found, truth, o);
}

double mspd(const PointsD& vertices, const Pose& found, const Pose& truth, const Symmetries& s, const PinholeCamera& camera,
            const PoseErrorOptions& o) {
  INFERMOD_CHECK(camera.fx > 0 && camera.fy > 0 && camera.width > 0, "MSPD: the camera needs fx, fy and width > 0");
  const ProjectedDifference f{pose_pair(vertices, found, truth, s), camera};
  INFERMOD_CHECK(f(Eigen::Matrix3d::Identity()) < HUGE_VAL,
                 "MSPD: a vertex of the template lies at or behind the camera (z <= 0); is the cloud in the camera's frame?");
  return minimize(f, s, found, truth, o);
}

}  // namespace infermod
