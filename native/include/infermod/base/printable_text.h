#pragma once
// Text from a file as an error message may quote it. Messages cross into Python (which
// decodes them as UTF-8) and onto terminals, so a quoted token must be valid UTF-8 without
// control characters, and short: a malformed file can hold a 100 KB "line".
#include <cstddef>
#include <string>
#include <string_view>

namespace infermod {

/// text with every byte that is not part of valid UTF-8, and every control character, written
/// as \xNN (a backslash as \\), cut after max_chars characters with "..." appended
/// (max_chars == 0: no cut).
std::string printable(std::string_view text, std::size_t max_chars = 80);

/// text with only the bytes that are not part of valid UTF-8 written as \xNN, the rest as it
/// is: the last line of defense for a whole message on its way into Python.
std::string utf8_safe(std::string_view text);

/// Whether text is valid UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_valid_utf8(std::string_view text);

}  // namespace infermod
