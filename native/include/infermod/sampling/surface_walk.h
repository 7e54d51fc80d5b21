#pragma once
// Moving a point across a triangle mesh (App. A): a displacement in the plane of the point's
// face is followed across edges, rotated about each shared edge into the next face's plane.
#include <cstdint>
#include <vector>

#include "infermod/sampling/surface_mesh.h"

namespace infermod {

/// True when face f may be entered: allowed is null (any face) or holds f (sorted).
bool face_allowed(const std::vector<std::int32_t>* allowed, std::int32_t f);

/// Moves (face, p) by displacement d (taken in face's plane), walking across shared edges into
/// allowed faces; at a boundary edge (or an edge into a face that is not allowed) the point stops on
/// that edge. At most max_crossings edges are crossed.
void walk_on_surface(const SurfaceMesh& mesh, std::int32_t& face, Eigen::Vector3d& p, Eigen::Vector3d d,
                     const std::vector<std::int32_t>* allowed, int max_crossings = 64);

/// gamma (a point on face gamma_face) mapped into the plane of face a (App. A, Fig. 64): a point
/// on a kept as it is; on a face sharing an edge with a, rotated about that edge into a's plane;
/// otherwise rotated about a's nearest edge, the one it lies farthest beyond (the unfolding keeps its distance to the edge line
/// and its position along it, and puts it on the far side of the edge).
Eigen::Vector3d map_onto_face_plane(const SurfaceMesh& mesh, std::int32_t a, std::int32_t gamma_face, const Eigen::Vector3d& gamma);

/// The point of triangle face nearest to q.
Eigen::Vector3d closest_point_on_face(const SurfaceMesh& mesh, std::int32_t face, const Eigen::Vector3d& q);

}  // namespace infermod
