#pragma once
// PLY (Stanford polygon format) reading and writing.
#include <string>

#include "infermod/io/cloud_file.h"

namespace infermod {

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

/// Reads a PLY file in any of the three encodings.
/// Vertex properties x, y, z (any numeric type) are required; nx, ny, nz and color
/// (red/green/blue[/alpha] as uchar 0..255 or float 0..1, also diffuse_red/...) are read when
/// present (integer colors are divided by 255, or 65535 for 16-bit types, and every color is
/// clamped to [0, 1]); every other property, and every other element, is skipped. Faces
/// (vertex_indices or vertex_index lists of any length >= 3) are fan-triangulated.
/// Throws Error naming the file, the line (ascii) or byte offset (binary) and what was expected
/// for a bad header, truncated data, wrong counts, indices out of range or NaN/Inf values.
/// ASCII files hold one element per line (blank lines are ignored); bytes after the last element
/// of a binary file are ignored. FileInfo::fields lists the vertex properties.
CloudFile read_ply(const std::string& path);

/// Writes cloud (positions, and normals and colors when present) and faces (may be empty).
/// Colors are written as uchar red/green/blue. Throws Error when the file cannot be written.
void write_ply(const std::string& path, const PointCloud& cloud, const Faces& faces = Faces(),
               PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace infermod
