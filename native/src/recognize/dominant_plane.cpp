#include "infermod/recognize/dominant_plane.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "infermod/base/random.h"
#include "infermod/base/error.h"

namespace infermod {
namespace {

bool inlier(const PointCloud& c, std::int32_t i, const Eigen::Vector3d& n, double d, double dist, double cos_n) {
  const Eigen::Vector3d x = c.positions.row(i).cast<double>().transpose();
  if (std::abs(n.dot(x) + d) > dist) return false;
  return !c.has_normals() || std::abs(c.normals.row(i).cast<double>().dot(n.transpose())) >= cos_n;
}

/// Robust sigma of the distances of the points within reach of the plane (normals agreeing);
/// 0 with fewer than 10 of them.
double plane_spread(const PointCloud& c, const Eigen::Vector3d& n, double d, double reach, double cos_n) {
  std::vector<double> dist;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(c.size()); ++i)
    if (inlier(c, i, n, d, reach, cos_n)) dist.push_back(std::abs(n.dot(c.positions.row(i).cast<double>().transpose()) + d));
  if (dist.size() < 10) return 0.0;
  std::nth_element(dist.begin(), dist.begin() + static_cast<std::ptrdiff_t>(dist.size() / 2), dist.end());
  return 1.4826 * dist[dist.size() / 2];
}

/// spread_sigmas robust sigmas of the points near the plane (within max_distance_factor x
/// distance), capped there.
double widened_distance(const PointCloud& c, const Eigen::Vector3d& n, double d, const DominantPlaneOptions& o, double cos_n) {
  if (o.spread_sigmas <= 0.0 || o.max_distance_factor <= 1.0) return o.distance;
  const double reach = o.max_distance_factor * o.distance;
  const double spread = plane_spread(c, n, d, reach, cos_n);
  if (spread <= 0.0) return o.distance;
  return std::min(reach, std::max(o.distance, o.spread_sigmas * spread));
}

}  // namespace

DominantPlane find_dominant_plane(const PointCloud& cloud, const DominantPlaneOptions& o) {
  const auto n = static_cast<std::int32_t>(cloud.size());
  INFERMOD_CHECK(n >= 3, "a plane needs at least 3 points, the cloud has " << n);
  INFERMOD_CHECK(o.distance > 0.0 && o.iterations >= 1 && o.score_points >= 3, "dominant plane: distance must be > 0, iterations >= 1, score_points >= 3");
  const double cos_n = std::cos(o.normal_angle_degrees * 3.14159265358979323846 / 180.0);
  Rng rng(o.seed);
  std::vector<std::int32_t> subset;
  const std::int32_t m = std::min(n, o.score_points);
  for (std::int32_t k = 0; k < m; ++k) subset.push_back(static_cast<std::int32_t>(rng.uniform() * n));
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  double best_d = 0.0;
  int best = -1;
  for (int it = 0; it < o.iterations; ++it) {
    const auto a = cloud.positions.row(static_cast<std::int32_t>(rng.uniform() * n)).cast<double>();
    const auto b = cloud.positions.row(static_cast<std::int32_t>(rng.uniform() * n)).cast<double>();
    const auto c = cloud.positions.row(static_cast<std::int32_t>(rng.uniform() * n)).cast<double>();
    Eigen::Vector3d nn = (b - a).cross(c - a).transpose();
    if (nn.norm() < 1e-12) continue;
    nn.normalize();
    const double d = -nn.dot(a.transpose());
    int count = 0;
    for (const std::int32_t i : subset) count += inlier(cloud, i, nn, d, o.distance, cos_n);
    if (count > best) best = count, best_n = nn, best_d = d;
  }
  DominantPlane out;
  double distance = o.distance;
  for (int refit = 0; refit < 3; ++refit) {
    if (refit == 2) {
      const double widened = widened_distance(cloud, best_n, best_d, o, cos_n);
      if (!(widened > distance)) break;
      distance = widened;
    }
    Indices in;
    for (std::int32_t i = 0; i < n; ++i)
      if (inlier(cloud, i, best_n, best_d, distance, cos_n)) in.push_back(i);
    out.inliers = in;
    if (in.size() < 3) break;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto i : in) mean += cloud.positions.row(i).cast<double>().transpose();
    mean /= static_cast<double>(in.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto i : in) {
      const Eigen::Vector3d x = cloud.positions.row(i).cast<double>().transpose() - mean;
      cov += x * x.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d nn = eig.eigenvectors().col(0);
    if (nn.dot(best_n) < 0) nn = -nn;
    best_n = nn, best_d = -nn.dot(mean);
  }
  out.normal = best_n;
  out.offset = best_d;
  out.spread = plane_spread(cloud, best_n, best_d, std::max(1.0, o.max_distance_factor) * o.distance, cos_n);
  return out;
}

}  // namespace infermod
