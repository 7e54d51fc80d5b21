#pragma once
// Format dispatch by file extension, for the CLI, the binding and the add-on.
#include <string>

#include "infermod/geometry/mesh.h"
#include "infermod/io/cloud_file.h"

namespace infermod {

/// Reads a point cloud (or the vertices of a mesh) from .ply, .pcd, .xyz, .pts, .txt, .csv or
/// .asc, chosen by extension (case-insensitive). Throws Error for an unknown extension, a
/// missing file, a malformed file or a cloud with no points.
CloudFile read_point_cloud(const std::string& path);

/// Reads a triangle mesh from .obj or .ply. Throws Error as above, and when it has no faces.
Mesh read_mesh(const std::string& path);

/// Writes cloud to .ply (binary unless ascii), .pcd (binary unless ascii) or .xyz/.txt/.csv/.pts.
void write_point_cloud(const std::string& path, const PointCloud& cloud, bool ascii = false);

}  // namespace infermod
