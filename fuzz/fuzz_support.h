#pragma once
// What every fuzz target shares: the input as a file (the readers take paths, as a user's file
// reaches them), and the checks a rejected input must pass (a message a user can act on).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>

#include "infermod/base/error.h"

namespace fuzz {

/// Writes the input to a per-process file in /dev/shm (memory, not disk: millions of runs)
/// named with ext, so extension dispatch is exercised too. Returns its path.
inline const std::string& input_file(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string path = "/dev/shm/infermod_fuzz_" + std::to_string(getpid()) + "." + ext;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

/// Strict UTF-8 check written here from RFC 3629, independent of the core's printable_text.
inline bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) { ++i; continue; }
    if (c >= 0xC2 && c <= 0xDF) { n = 1; cp = c & 0x1F; }
    else if (c >= 0xE0 && c <= 0xEF) { n = 2; cp = c & 0x0F; }
    else if (c >= 0xF0 && c <= 0xF4) { n = 3; cp = c & 0x07; }
    else return false;
    if (i + n >= s.size()) return false;
    for (std::size_t k = 1; k <= n; ++k) {
      const unsigned char t = static_cast<unsigned char>(s[i + k]);
      if ((t & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (t & 0x3F);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

/// A rejected input must give a non-empty, valid UTF-8 message of bounded length (quoted file
/// content is cut at about 80 characters); anything else is a finding, so abort.
inline void check_message(const infermod::Error& e) {
  const std::string_view m = e.what();
  const char* problem = m.empty() ? "empty message" : !valid_utf8(m) ? "message is not valid UTF-8"
                        : m.size() > 1024 ? "message longer than 1024 bytes" : nullptr;
  if (problem) {
    std::fprintf(stderr, "fuzz: %s: [%.*s]\n", problem, static_cast<int>(m.size() > 2048 ? 2048 : m.size()), m.data());
    std::abort();
  }
}

}  // namespace fuzz
