#pragma once
// Topological soundness of a mesh: is it a closed, oriented, manifold solid?
#include <cstddef>

#include "infermod/geometry/mesh.h"

namespace infermod {

struct MeshTopology {
  std::size_t vertices = 0;            ///< after welding vertices at identical positions
  std::size_t faces = 0;               ///< non-degenerate faces (a face using one vertex twice is skipped)
  std::size_t edges = 0;               ///< undirected edges
  std::size_t boundary_edges = 0;      ///< edges used by one face
  std::size_t nonmanifold_edges = 0;   ///< edges used by more than two faces
  std::size_t misoriented_edges = 0;   ///< two-face edges traversed in the same direction by both faces
  std::size_t nonmanifold_vertices = 0;  ///< vertices whose faces form more than one fan
  std::size_t components = 0;          ///< connected pieces (through shared vertices)
  bool manifold = false;               ///< no non-manifold edge or vertex
  bool watertight = false;             ///< manifold, closed (no boundary edge) and consistently oriented
};

/// Counts the above. Vertices at bitwise-identical positions are welded first (meshes exported
/// with split seams count as connected). Throws Error for an invalid mesh.
MeshTopology mesh_topology(const Mesh& mesh);

/// Number of mesh edges that pierce a face they are not incident to (segment-triangle crossings
/// found with the Embree RayCaster): 0 for a mesh without self-intersections; every pair of
/// crossing triangles contributes at least one. Throws Error for an invalid or empty mesh.
std::size_t count_self_intersections(const Mesh& mesh);

}  // namespace infermod
