#pragma once
// PCD (Point Cloud Library format) reading and writing.
#include <Eigen/Geometry>
#include <string>

#include "infermod/io/cloud_file.h"

namespace infermod {

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };

/// Reads a PCD file (v0.7 header; DATA ascii, binary or binary_compressed with LZF).
/// Fields x y z are required; normal_x normal_y normal_z and rgb or rgba (packed into a float or
/// uint32) are read when present; other fields, including multi-count ones, are skipped.
/// Points whose x, y or z is NaN (the missing pixels of an organized cloud) or whose normal is
/// NaN are dropped and counted in FileInfo::dropped_invalid; Inf is an error. The VIEWPOINT
/// translation becomes PointCloud::viewpoint.
/// Throws Error naming the file, line or byte offset and what was expected.
CloudFile read_pcd(const std::string& path);

/// Writes cloud as PCD v0.7 with fields x y z [normal_x normal_y normal_z] [rgb].
void write_pcd(const std::string& path, const PointCloud& cloud,
               PcdEncoding encoding = PcdEncoding::Binary);

/// Writes an organized cloud as PCD: grid holds width * height points row-major (a row of NaN
/// for a pixel without a return), fields x y z, and VIEWPOINT the sensor's position and
/// orientation in the cloud's frame (PCL's sensor_origin and sensor_orientation). read_pcd gives
/// back the finite points, the size in FileInfo, and the viewpoint. Throws Error when the grid
/// has not width * height rows or a row is partly NaN.
void write_organized_pcd(const std::string& path, const Points& grid, int width, int height, const Eigen::Vector3f& origin,
                         const Eigen::Quaternionf& orientation, PcdEncoding encoding = PcdEncoding::Binary);

}  // namespace infermod
