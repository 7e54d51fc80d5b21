#pragma once
// What a reader returns: the points, any faces, and a description of the file for `infermod info`.
#include <string>
#include <vector>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

struct FileInfo {
  std::string format;               ///< e.g. "ply binary_little_endian", "pcd binary_compressed", "xyz"
  std::vector<std::string> fields;  ///< properties/fields/columns in file order, skipped ones included
  std::size_t width = 0;            ///< organized clouds (PCD): columns; 0 when unorganized
  std::size_t height = 0;           ///< organized clouds (PCD): rows; 0 when unorganized
  std::optional<Eigen::Vector4f> viewpoint_orientation;  ///< PCD VIEWPOINT's qw qx qy qz, when the file has a VIEWPOINT
  std::size_t dropped_invalid = 0;  ///< points dropped because they were NaN (organized PCD pixels without data)
};

struct CloudFile {
  PointCloud cloud;
  Faces faces;  ///< triangles (polygons fan-triangulated); 0 rows for a pure point cloud
  FileInfo info;
};

}  // namespace infermod
