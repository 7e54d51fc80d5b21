#include "infermod/recognize/icp_refine.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {
namespace {

Eigen::Matrix3d small_rotation(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

IcpResult icp_refine(const CloudView& cloud, const PointsD& source, const PointsD& source_normals,
                     const Similarity& initial, const IcpOptions& o, const Eigen::VectorXd& weights) {
  INFERMOD_CHECK(o.iterations >= 1 && o.max_distance > 0.0, "ICP needs iterations >= 1 and max_distance > 0");
  INFERMOD_CHECK(source.rows() == source_normals.rows(), "ICP: source points and normals differ in count");
  INFERMOD_CHECK(weights.size() == 0 || weights.size() == source.rows(), "ICP: weights do not match the source");
  const double cos_normal = std::cos(o.normal_angle_degrees * 3.14159265358979323846 / 180.0);
  IcpResult result;
  result.transform = initial;
  for (int it = 0; it < o.iterations; ++it) {
    const double gate = (it < o.initial_iterations && o.initial_max_distance > 0.0) ? o.initial_max_distance : o.max_distance;
    const Similarity& t = result.transform;
    // Pairs: mapped source point y, cloud point q with normal n, weight.
    std::vector<Eigen::Vector3d> ys, qs, ns;
    std::vector<double> ws;
    for (Eigen::Index i = 0; i < source.rows(); ++i) {
      const Eigen::Vector3d y = t.apply(source.row(i).transpose());
      float d2 = 0.0f;
      const std::int32_t j = cloud.nearest_active(y.cast<float>(), static_cast<float>(gate), d2);
      if (j < 0) continue;
      const Eigen::Vector3d q = cloud.positions.row(j).cast<double>().transpose();
      if ((q - y).norm() > gate) continue;
      const Eigen::Vector3d n = cloud.normals.row(j).cast<double>().transpose();
      if (n.dot(t.apply_normal(source_normals.row(i).transpose())) < cos_normal) continue;
      ys.push_back(y), qs.push_back(q), ns.push_back(n);
      ws.push_back(weights.size() ? weights[i] : 1.0);
    }
    const int m = static_cast<int>(ys.size());
    if (m < o.min_pairs) break;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& y : ys) centroid += y;
    centroid /= m;
    // Unknowns: rotation (3), translation (3) and, with estimate_scale, a relative scale step,
    // all about the centroid: y' = (1 + sigma) dr (y - c) + c + tau.
    const int dof = o.estimate_scale ? 7 : 6;
    Eigen::Matrix<double, 7, 7> a = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
    double sq = 0.0, wsum = 0.0;
    for (int k = 0; k < m; ++k) {
      Eigen::Matrix<double, 7, 1> j;
      j.head<3>() = (ys[k] - centroid).cross(ns[k]);
      j.segment<3>(3) = ns[k];
      j[6] = o.estimate_scale ? (ys[k] - centroid).dot(ns[k]) : 0.0;
      const double r = (ys[k] - qs[k]).dot(ns[k]);
      a += ws[k] * j * j.transpose();
      b -= ws[k] * j * r;
      sq += ws[k] * r * r, wsum += ws[k];
    }
    // Damping: a flat patch does not constrain sliding or spinning in its plane.
    const double lambda = 1e-3 * a.topLeftCorner(dof, dof).trace() / dof + 1e-12;
    a.diagonal().head(dof).array() += lambda;
    Eigen::Matrix<double, 7, 1> x = Eigen::Matrix<double, 7, 1>::Zero();
    if (o.estimate_scale) {
      x = a.ldlt().solve(b);
    } else {
      const Eigen::Matrix<double, 6, 6> rigid = a.topLeftCorner<6, 6>();
      x.head<6>() = rigid.ldlt().solve(b.head<6>());
    }
    const double sigma = std::clamp(x[6], -o.max_scale_step, o.max_scale_step);
    const Eigen::Matrix3d dr = small_rotation(x.head<3>());
    // y' = (1 + sigma) dr (y - c) + c + tau, composed with y = s R p + t.
    const Eigen::Vector3d tau = x.segment<3>(3);
    result.transform.scale = (1.0 + sigma) * t.scale;
    result.transform.rotation = dr * t.rotation;
    if (o.estimate_scale)
      result.transform.translation = (1.0 + sigma) * (dr * (t.translation - centroid)) + centroid + tau;
    else  // the rigid step as it always was, to the last bit
      result.transform.translation = dr * t.translation + (centroid + tau - dr * centroid);
    result.pairs = m;
    result.rms = std::sqrt(sq / std::max(wsum, 1e-300));
    result.iterations = it + 1;
    result.moved = true;
    const double step = tau.norm() + (x.head<3>().norm() + std::abs(sigma)) * gate;
    if (step < o.tolerance * gate && it >= o.initial_iterations) break;
  }
  return result;
}

}  // namespace infermod
