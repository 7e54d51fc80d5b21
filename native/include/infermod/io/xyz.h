#pragma once
// Plain-text point lists: .xyz, .pts, .txt, .csv, .asc.
#include <string>

#include "infermod/io/cloud_file.h"

namespace infermod {

/// Reads one point per line, values separated by whitespace and/or commas. The column count
/// is taken from the first data line and must be the same on every line:
///   3: x y z           6: x y z nx ny nz (when the last three form a unit vector on every
///   line) or x y z r g b (color, 0..255 when any value exceeds 1, else 0..1)
///   4: x y z intensity 7: x y z intensity r g b (the Leica PTS layout) or x y z r g b intensity
///   9: x y z r g b nx ny nz or x y z nx ny nz r g b (decided by which triple is unit length)
/// Lines starting with '#' or '//' are comments; a first line holding a single integer (the
/// PTS point count) or a header of non-numeric words is skipped and checked.
/// Throws Error naming the file, the line and what was expected.
CloudFile read_xyz(const std::string& path);

/// Writes "x y z[ nx ny nz][ r g b]" lines (colors as 0..255 integers).
void write_xyz(const std::string& path, const PointCloud& cloud);

}  // namespace infermod
