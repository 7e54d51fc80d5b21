#pragma once
// Cache files shared by concurrent runs (tile jobs under xargs -P, two Blender sessions) are
// replaced whole: a reader sees the old file or the new one, never a mix.
#include <string>

namespace infermod {

/// Writes bytes to path through a temporary file of this writer's own in the same folder
/// (created when missing), then renames it over path. what names the file in errors ("the
/// prior library"). Throws Error when the folder or the file cannot be written.
void write_file_atomically(const std::string& path, const std::string& bytes, const std::string& what);

}  // namespace infermod
