#pragma once
// Zero-area faces out of a mesh given by a user. They carry no surface, but their vertices
// count in the bounding box that sizes a template (units, delta), so a box with slivers
// reaching far out is analyzed as a much larger object.
#include <cstddef>

#include "infermod/geometry/mesh.h"

namespace infermod {

struct DegenerateFaceRemoval {
  Mesh mesh;                      ///< the faces with area, the vertices they use (in their order), their normals
  std::size_t faces_removed = 0;  ///< zero-area faces dropped
  std::size_t vertices_removed = 0;  ///< vertices only those faces used
};

/// mesh without its zero-area faces (twice the area at most 1e-12 of the longest edge squared,
/// the test sampling/surface_mesh applies, in double precision) and without the vertices that
/// only they used; vertices no face used are kept as they were. The mesh must be valid
/// (validate_mesh).
DegenerateFaceRemoval remove_degenerate_faces(const Mesh& mesh);

}  // namespace infermod
