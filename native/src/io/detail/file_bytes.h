#pragma once
// Whole-file reading for the format readers: one read into memory, then parsing from the buffer
// (the fastest route on this kind of machine, and it makes byte offsets in messages exact).
#include <cstdint>
#include <cstring>
#include <string>

namespace infermod::detail {

/// The bytes of path. Throws Error naming the file when it is missing, a folder or unreadable.
std::string read_file_bytes(const std::string& path);

/// Writes bytes to path, replacing it. Throws Error naming the file on failure.
void write_file_bytes(const std::string& path, const std::string& bytes);

/// Lower-case extension without the dot ("ply"), or "" when there is none.
std::string lower_extension(const std::string& path);

/// Value of type T stored at p in little- (or big-) endian byte order.
template <typename T>
T load_scalar(const char* p, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace infermod::detail
