#pragma once
// Joining pieces of a triangle mesh that meet along seams: coincident vertices merged, and
// seam edges split where the other side has a vertex, so the pieces share edges.
#include <cstdint>

#include "infermod/geometry/cut_by_plane.h"

namespace infermod {

struct WeldSeamsResult {
  std::int32_t welded = 0;       ///< vertices merged into another within the tolerance
  std::int32_t split_edges = 0;  ///< boundary edges split at vertices lying on them (T-junctions)
  std::int32_t dropped_faces = 0;  ///< faces that collapsed (two corners welded into one)
};

/// Merges vertices closer than tolerance (length, > 0), then splits every boundary edge (an
/// edge without its reverse in another face) at the boundary vertices lying within tolerance
/// of its interior, so the two sides of a seam whose loops coincide as curves but were cut at
/// different points share edges; faces that collapsed are dropped and unused vertices removed.
/// Throws Error for tolerance <= 0 or a face naming a missing vertex.
WeldSeamsResult weld_seams(TriangleMeshD& mesh, double tolerance);

}  // namespace infermod
