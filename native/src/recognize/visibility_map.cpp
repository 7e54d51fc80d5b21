#include "infermod/recognize/visibility_map.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "infermod/base/error.h"

namespace infermod {
namespace {

constexpr std::size_t kMaxCells = std::size_t{1} << 24;  // 64 MB of depths at most

/// Two unit axes completing the unit view axis to a right-handed frame (rows).
Eigen::Matrix3d frame_around(const Eigen::Vector3d& forward) {
  const Eigen::Vector3d helper = std::abs(forward.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d u = helper.cross(forward).normalized(), w = forward.cross(u);
  Eigen::Matrix3d m;
  m.row(0) = u.transpose(), m.row(1) = w.transpose(), m.row(2) = forward.transpose();
  return m;
}

}  // namespace

VisibilityMap::VisibilityMap(const Points& positions, const Eigen::Vector3f& viewpoint, double density, const VisibilityMapOptions& o) {
  INFERMOD_CHECK(positions.rows() > 0, "visibility map: no points");
  INFERMOD_CHECK(viewpoint.allFinite(), "visibility map: the viewpoint is not finite");
  INFERMOD_CHECK(density > 0.0 && std::isfinite(density), "visibility map: density must be > 0, got " << density);
  INFERMOD_CHECK(o.cell_spacings > 0.0, "visibility map: cell_spacings must be > 0, got " << o.cell_spacings);
  INFERMOD_CHECK(o.max_off_axis_degrees > 0.0 && o.max_off_axis_degrees <= 85.0, "visibility map: max_off_axis_degrees must be in (0, 85]");
  INFERMOD_CHECK(o.empty_gap_cells >= -1, "visibility map: empty_gap_cells must be >= -1, got " << o.empty_gap_cells);
  empty_gap_cells_ = o.empty_gap_cells;
  eye_ = viewpoint.cast<double>();
  Eigen::Vector3d centroid = positions.colwise().mean().transpose().cast<double>();
  INFERMOD_CHECK((centroid - eye_).norm() > 0.0, "visibility map: the viewpoint lies at the cloud's centroid");
  axes_ = frame_around((centroid - eye_).normalized());
  min_forward_ = std::cos(o.max_off_axis_degrees * 3.14159265358979323846 / 180.0);

  // Image coordinates of every mappable point, and the median forward distance for the cell size.
  const Eigen::Index n = positions.rows();
  std::vector<Eigen::Vector2d> image(static_cast<std::size_t>(n));
  std::vector<float> range(static_cast<std::size_t>(n), -1.0f);
  std::vector<double> forward;
  double umin = 1e300, umax = -1e300, wmin = 1e300, wmax = -1e300;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = positions.row(i).transpose().cast<double>() - eye_;
    const Eigen::Vector3d a = axes_ * d;
    const double r = d.norm();
    if (!(a.z() > min_forward_ * r)) continue;
    image[static_cast<std::size_t>(i)] = {a.x() / a.z(), a.y() / a.z()};
    range[static_cast<std::size_t>(i)] = static_cast<float>(r);
    forward.push_back(a.z());
    umin = std::min(umin, a.x() / a.z()), umax = std::max(umax, a.x() / a.z());
    wmin = std::min(wmin, a.y() / a.z()), wmax = std::max(wmax, a.y() / a.z());
  }
  if (forward.empty()) return;  // nothing in front of the viewpoint: an empty map
  std::nth_element(forward.begin(), forward.begin() + static_cast<std::ptrdiff_t>(forward.size() / 2), forward.end());
  const double median = forward[forward.size() / 2];
  cell_ = o.cell_spacings / std::sqrt(density) / median;
  const auto cells_for = [&](double c) { return (std::floor((umax - umin) / c) + 1.0) * (std::floor((wmax - wmin) / c) + 1.0); };
  while (cells_for(cell_) > static_cast<double>(kMaxCells)) cell_ *= 1.5;
  u0_ = umin, w0_ = wmin;
  nu_ = static_cast<std::size_t>(std::floor((umax - umin) / cell_)) + 1;
  nw_ = static_cast<std::size_t>(std::floor((wmax - wmin) / cell_)) + 1;
  depth_.assign(nu_ * nw_, std::numeric_limits<float>::infinity());
  for (Eigen::Index i = 0; i < n; ++i) {
    const float r = range[static_cast<std::size_t>(i)];
    if (r < 0.0f) continue;
    const auto& p = image[static_cast<std::size_t>(i)];
    const auto cu = std::min(nu_ - 1, static_cast<std::size_t>((p.x() - u0_) / cell_));
    const auto cw = std::min(nw_ - 1, static_cast<std::size_t>((p.y() - w0_) / cell_));
    float& depth = depth_[cw * nu_ + cu];
    depth = std::min(depth, r);
  }
}

bool VisibilityMap::cell_of(const Eigen::Vector3d& d, std::size_t& cell) const {
  const Eigen::Vector3d a = axes_ * d;
  if (!(a.z() > min_forward_ * d.norm())) return false;
  const double u = (a.x() / a.z() - u0_) / cell_, w = (a.y() / a.z() - w0_) / cell_;
  if (!(u >= 0.0 && w >= 0.0 && u < static_cast<double>(nu_) && w < static_cast<double>(nw_))) return false;
  cell = static_cast<std::size_t>(w) * nu_ + static_cast<std::size_t>(u);
  return true;
}

bool VisibilityMap::in_empty_gap(std::size_t cell) const {
  if (empty_gap_cells_ < 0) return false;
  const auto cu = static_cast<std::ptrdiff_t>(cell % nu_), cw = static_cast<std::ptrdiff_t>(cell / nu_);
  for (std::ptrdiff_t dw = -empty_gap_cells_; dw <= empty_gap_cells_; ++dw)
    for (std::ptrdiff_t du = -empty_gap_cells_; du <= empty_gap_cells_; ++du) {
      const std::ptrdiff_t u = cu + du, w = cw + dw;
      if (u < 0 || w < 0 || u >= static_cast<std::ptrdiff_t>(nu_) || w >= static_cast<std::ptrdiff_t>(nw_)) return false;
      if (std::isfinite(depth_[static_cast<std::size_t>(w) * nu_ + static_cast<std::size_t>(u)])) return false;
    }
  return true;
}

Visibility VisibilityMap::classify(const Eigen::Vector3d& x, double tolerance) const {
  if (depth_.empty()) return Visibility::Unknown;
  const Eigen::Vector3d d = x - eye_;
  std::size_t cell = 0;
  if (!cell_of(d, cell)) return Visibility::Unknown;
  const double observed = depth_[cell];
  if (!std::isfinite(observed)) return in_empty_gap(cell) ? Visibility::Behind : Visibility::Unknown;
  const double r = d.norm();
  if (observed < r - tolerance) return Visibility::Hidden;
  if (observed > r + tolerance) return Visibility::Behind;
  return Visibility::Surface;
}

Visibility VisibilityMap::classify_surface(const Eigen::Vector3d& x, const Eigen::Vector3d& n, double tolerance,
                                           double min_facing_cosine) const {
  const Eigen::Vector3d to_eye = eye_ - x;
  if (n.dot(to_eye) <= min_facing_cosine * to_eye.norm()) return Visibility::Hidden;
  return classify(x, tolerance);
}

}  // namespace infermod
