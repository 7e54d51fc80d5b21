#pragma once
// Wavefront OBJ meshes (the usual template format).
#include <string>

#include "infermod/geometry/mesh.h"

namespace infermod {

/// Reads v, vn and f records (f with v, v/vt, v//vn or v/vt/vn, negative indices relative to
/// the end); polygons are fan-triangulated; other records (vt, g, o, s, usemtl, mtllib, l) are
/// ignored. When every face corner names a normal, vertex_normals holds, per vertex, the
/// normalized sum of the normals its corners name; otherwise it is empty. (Each vn is normalized
/// before summing; a vertex no face uses, or whose normals cancel, gets (0, 0, 0).)
/// Indices must refer to records that appear earlier in the file. A '#' starts a comment anywhere.
/// Throws Error naming the file, line and what was expected (bad numbers, an index out of
/// range, a face with fewer than three corners, NaN/Inf, no faces at all).
Mesh read_obj(const std::string& path);

/// Writes v (and vn when present) and f records with 1-based indices.
void write_obj(const std::string& path, const Mesh& mesh);

}  // namespace infermod
