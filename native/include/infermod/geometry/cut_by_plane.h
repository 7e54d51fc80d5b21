#pragma once
// Cutting a triangle mesh along a plane, in double precision, keeping it conforming: the
// building block of the faces solid of Generate (region, joint planes).
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace infermod {

/// A triangle mesh under construction (growing arrays, double precision).
struct TriangleMeshD {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;  ///< counter-clockwise seen from outside
};

/// Splits every triangle that crosses the plane normal . x = offset into triangles lying on one
/// side; a new vertex is made once per cut edge, so neighbors share it and the mesh stays
/// conforming. Vertices within eps (length) of the plane count as on it, so a cut through a
/// vertex makes no sliver. Orientation is kept. Returns the number of triangles split.
std::int32_t cut_by_plane(TriangleMeshD& mesh, const Eigen::Vector3d& normal, double offset, double eps);

/// Keeps the triangles lying on the side normal . x <= offset (within eps); a triangle in the
/// plane is kept when it faces +normal (it closes the kept side). Call cut_by_plane first so no
/// triangle straddles the plane. Unused vertices stay (weld_seams drops them).
void keep_below_plane(TriangleMeshD& mesh, const Eigen::Vector3d& normal, double offset, double eps);

}  // namespace infermod
