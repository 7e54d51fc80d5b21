#pragma once
// Plain data types shared by every part of the core.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace infermod {

/// #P by 3 float32 rows; row-major so that numpy arrays map onto it without copies.
using Points = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 3 vertex indices of triangles, counter-clockwise seen from outside.
using Faces = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Index list into a point set.
using Indices = std::vector<std::int32_t>;

/// A point cloud. normals and colors are either empty (0 rows) or have one row per position.
struct PointCloud {
  Points positions;
  Points normals;  ///< unit vectors, or 0 rows when the cloud has none
  Points colors;   ///< linear RGB in [0, 1], or 0 rows when the cloud has none
  /// Sensor position in the cloud's frame when the file records one (PCD VIEWPOINT); used to
  /// orient estimated normals towards the scanner.
  std::optional<Eigen::Vector3f> viewpoint;

  std::size_t size() const { return static_cast<std::size_t>(positions.rows()); }
  bool empty() const { return positions.rows() == 0; }
  bool has_normals() const { return normals.rows() > 0; }
  bool has_colors() const { return colors.rows() > 0; }
};

/// The points of cloud at the given indices, with their normals and colors.
PointCloud select_points(const PointCloud& cloud, const Indices& indices);

/// Throws Error unless every array of cloud has a matching row count and every value is finite.
/// what names the cloud in the message (e.g. a file name or "input").
void validate_point_cloud(const PointCloud& cloud, const char* what);

}  // namespace infermod
