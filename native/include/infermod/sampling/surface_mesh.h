#pragma once
// A triangle mesh prepared for sampling on its surface: per-face areas and unit normals, and
// the face across each face edge (so that samples can walk from face to face, App. A).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// #P by 3 double rows: positions computed in double (samples, sub-samples, frames).
using PointsD = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct SurfaceMesh {
  Points vertices;  ///< #V by 3, as given
  Faces faces;      ///< #F by 3, as given
  /// #F by 3 unit normals, (b - a) x (c - a) normalized; zero rows for zero-area faces.
  PointsD face_normals;
  std::vector<double> face_areas;  ///< #F areas (0 for degenerate faces)
  /// #F by 3: across[f, e] is the face sharing edge e of f (the edge from corner e to corner
  /// (e + 1) % 3), or -1 when the edge is a boundary, non-manifold (more than two faces), or
  /// touches a zero-area face.
  Faces across;
  /// The unique undirected edges, as welded vertex pairs (see build_surface_mesh).
  std::vector<std::array<std::int32_t, 2>> edges;
  /// #F by 3: face_edges[f, e] is the index into edges of edge e of face f.
  Faces face_edges;
  /// For each unique edge, the number of non-degenerate faces using it (1 = boundary, 2 =
  /// manifold, more = non-manifold), and its first two faces (-1 when absent).
  std::vector<std::int32_t> edge_face_count;
  std::vector<std::array<std::int32_t, 2>> edge_faces;
  /// 3F rows: row 3 f + e holds the unit direction of edge e of face f (corner e to e + 1) and
  /// its unit outward normal within the face's plane; zero for zero-area faces.
  PointsD edge_directions;
  PointsD edge_outwards;
  double total_area = 0.0;
  double diagonal = 0.0;  ///< bounding-box diagonal of the vertices

  std::int32_t face_count() const { return static_cast<std::int32_t>(faces.rows()); }
  Eigen::Vector3d corner(std::int32_t face, int c) const {
    return vertices.row(faces(face, c)).transpose().cast<double>();
  }
};

/// Prepares a mesh for surface sampling. Vertices at bitwise-identical positions are welded
/// for the adjacency (a mesh exported with split vertices along seams stays walkable); the
/// vertex and face arrays are kept as given.
/// Throws Error for an empty mesh, an out-of-range face index, a NaN/Inf coordinate, or a mesh
/// whose faces all have zero area.
SurfaceMesh build_surface_mesh(const Points& vertices, const Faces& faces);

}  // namespace infermod
