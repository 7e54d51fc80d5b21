#pragma once
#include "infermod/geometry/point_cloud.h"

namespace infermod {

/// A triangle mesh. vertex_normals is empty or has one row per vertex.
struct Mesh {
  Points vertices;
  Faces faces;
  Points vertex_normals;

  std::size_t vertex_count() const { return static_cast<std::size_t>(vertices.rows()); }
  std::size_t face_count() const { return static_cast<std::size_t>(faces.rows()); }
};

/// Throws Error when a face index is out of range or a coordinate is not finite.
void validate_mesh(const Mesh& mesh, const char* what);

}  // namespace infermod
