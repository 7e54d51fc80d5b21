#pragma once
// Small scanning primitives for the text readers (ascii PLY, OBJ). They work on a whole-file
// buffer with std::from_chars, because iostream extraction is an order of magnitude slower and
// locale-dependent. Every function leaves the cursor untouched when it fails, so callers can
// report exactly what was found.
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <system_error>

namespace infermod::detail {

/// Separators inside a line: '\r' counts, so "\r\n" files need no special handling.
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  return p;
}

/// Walks a buffer line by line, counting lines from first_line (1-based numbers in messages).
class LineCursor {
 public:
  LineCursor(const char* begin, const char* end, std::size_t first_line = 1)
      : p_(begin), end_(end), next_line_(first_line) {}

  /// The next line without its '\n' (a trailing '\r' is left for is_blank to swallow);
  /// false at the end of the buffer.
  bool next(const char*& line_begin, const char*& line_end) {
    if (p_ >= end_) return false;
    line_begin = p_;
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    line_end = nl ? static_cast<const char*>(nl) : end_;
    p_ = nl ? line_end + 1 : end_;
    line_ = next_line_++;
    return true;
  }

  /// Number of the line last returned by next().
  std::size_t line() const { return line_; }
  /// Where the next line starts (the byte after the last '\n' consumed).
  const char* position() const { return p_; }
  bool at_end() const { return p_ >= end_; }

 private:
  const char* p_;
  const char* end_;
  std::size_t next_line_;
  std::size_t line_ = 0;
};

/// True when the line holds only blanks.
inline bool is_blank_line(const char* p, const char* end) { return skip_blanks(p, end) == end; }

/// The next whitespace-separated token (empty at the end of the line); advances p past it.
inline std::string_view next_token(const char*& p, const char* end) {
  p = skip_blanks(p, end);
  const char* start = p;
  while (p < end && !is_blank(*p)) ++p;
  return std::string_view(start, static_cast<std::size_t>(p - start));
}

/// Parses a number starting at p (after blanks). from_chars rejects a leading '+', which some
/// writers emit, so it is skipped here. On success p points just past the number.
template <typename T>
bool parse_number(const char*& p, const char* end, T& value) {
  const char* q = skip_blanks(p, end);
  if (q < end && *q == '+' && q + 1 < end && *(q + 1) != '-') ++q;
  const auto result = std::from_chars(q, end, value);
  if (result.ec != std::errc() || result.ptr == q) return false;
  p = result.ptr;
  return true;
}

/// Like parse_number but the number must also end the token (no "1.5abc").
template <typename T>
bool parse_field(const char*& p, const char* end, T& value) {
  const char* q = p;
  if (!parse_number(q, end, value)) return false;
  if (q < end && !is_blank(*q)) return false;
  p = q;
  return true;
}

}  // namespace infermod::detail
