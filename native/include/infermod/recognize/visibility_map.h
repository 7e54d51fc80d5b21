#pragma once
// What a single scanner position saw: a depth map of the cloud around the viewpoint. Beyond
// the dissertation, whose verification looked only at the points near a posed template: with
// one view, most of an object is hidden behind its neighbors, so "how much of the template
// the cloud covers" punishes occlusion. Seen from the scanner, each point of a posed template
// is either hidden (something observed lies in front of it), on an observed surface, or in
// free space the scanner looked through (something observed lies behind it); only the last two
// say anything about the pose.
#include <Eigen/Core>
#include <vector>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct VisibilityMapOptions {
  /// Side of a map cell, in mean point spacings (1 / sqrt(density)) at the cloud's median
  /// distance from the viewpoint: wide enough that a scanned surface leaves few cells empty.
  /// > 0.
  double cell_spacings = 1.5;
  /// Directions more than this far off the axis from the viewpoint to the cloud's centroid are
  /// not mapped (degrees, in (0, 85]); the map is a pinhole projection.
  double max_off_axis_degrees = 75.0;
  /// A direction with no observation counts as looked through (the scanner saw nothing there,
  /// out to its range) when every cell within this many cells of it is empty too, inside the
  /// map; -1 = such directions are unknown. A gap of 2 x 1 + 1 = 3 cells is wider than a
  /// scanned surface leaves between its points, yet a surface that returns nothing (black or
  /// shiny) would read as free space, so it is a choice for range scanners and depth cameras
  /// alike (docs/reconstruct.md has the measurements).
  int empty_gap_cells = 1;
};

enum class Visibility {
  Unknown,  ///< off the map, or nothing observed in that direction but next to observations
  Hidden,   ///< something observed lies in front of it
  Surface,  ///< the first observed surface in that direction is here
  Behind,   ///< the first observed surface lies behind it, or none lies anywhere around it: the scanner looked through it
};

class VisibilityMap {
 public:
  VisibilityMap() = default;
  /// Maps positions (every observed point) as seen from viewpoint; density is points per unit
  /// area on the surfaces. Throws Error for no points, a non-finite viewpoint or density <= 0.
  VisibilityMap(const Points& positions, const Eigen::Vector3f& viewpoint, double density, const VisibilityMapOptions& options = {});

  /// Where x lies against the first observed surface in its direction, within tolerance
  /// (length) of it counting as on it.
  Visibility classify(const Eigen::Vector3d& x, double tolerance) const;
  /// classify for a surface point x with outward normal n (unit): Hidden also when the surface
  /// faces away from the viewpoint or meets its line of sight at a cosine of min_facing_cosine
  /// or less (grazing surfaces are sampled too sparsely to count).
  Visibility classify_surface(const Eigen::Vector3d& x, const Eigen::Vector3d& n, double tolerance,
                              double min_facing_cosine = 0.2) const;
  const Eigen::Vector3d& viewpoint() const { return eye_; }
  bool empty() const { return depth_.empty(); }

 private:
  bool cell_of(const Eigen::Vector3d& d, std::size_t& cell) const;
  /// Whether every cell within empty_gap_cells_ of cell lies inside the map and is empty.
  bool in_empty_gap(std::size_t cell) const;

  Eigen::Vector3d eye_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes_ = Eigen::Matrix3d::Identity();  ///< rows: two image axes, then the view axis
  double min_forward_ = 0.0;  ///< cos of the largest off-axis angle
  double cell_ = 0.0;         ///< cell side in image-plane units (tangent of the angle)
  double u0_ = 0.0, w0_ = 0.0;
  std::size_t nu_ = 0, nw_ = 0;
  int empty_gap_cells_ = 1;
  std::vector<float> depth_;  ///< per cell, distance from the eye to the nearest point (inf = none)
};

}  // namespace infermod
