#pragma once
// The largest plane of a cloud by RANSAC (Fischler and Bolles 1981), used to take a floor or
// table out of a scene before recognition. The dissertation has no such step: its seeds land
// on the floor as often as on objects, and every flat template patch matches a floor.
#include <cstdint>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct DominantPlaneOptions {
  double distance = 0.0;             ///< inlier distance to the plane (length); > 0
  double normal_angle_degrees = 30;  ///< inliers' normals within this angle of the plane's (when the cloud has normals)
  int iterations = 300;              ///< RANSAC draws
  std::int32_t score_points = 20000; ///< draws are scored on at most this many points (a fixed random subset)
  std::uint64_t seed = 1;
  /// Beyond a fixed distance: a real floor or table is rougher than a scanner's synthetic one
  /// (depth noise, a warped board). After the fit, the inlier distance widens to spread_sigmas
  /// robust sigmas (1.4826 x the median distance) of the points within max_distance_factor x
  /// distance of the plane, up to that; 0 = keep distance.
  double spread_sigmas = 2.5;
  double max_distance_factor = 4.0;
};

struct DominantPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit
  double offset = 0.0;                ///< plane: normal . x + offset = 0
  Indices inliers;                    ///< over the whole cloud, increasing
  /// Robust sigma (1.4826 x the median distance) of the points near the final plane (within
  /// max_distance_factor x distance, normals agreeing): how far a real table departs from one
  /// rigid plane; 0 with fewer than 10 such points.
  double spread = 0.0;
};

/// The plane with the most inliers, refitted by least squares to them. Deterministic for a seed.
/// Throws Error for fewer than 3 points or bad options.
DominantPlane find_dominant_plane(const PointCloud& cloud, const DominantPlaneOptions& options);

}  // namespace infermod
