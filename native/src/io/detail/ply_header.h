#pragma once
// The PLY header model and its parser, kept apart from the body readers in ply.cpp so that the
// grammar of the header (keywords, types, counts) sits in one small place.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "infermod/io/ply.h"

namespace infermod::detail {

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::size_t ply_type_size(PlyType type);
inline bool ply_type_is_integer(PlyType type) { return type != PlyType::Float32 && type != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType type = PlyType::Float32;        ///< the value type, or the item type of a list
  PlyType count_type = PlyType::UInt8;    ///< lists only
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t line = 0;  ///< header line that declared the element, for messages

  /// Index of the property called name, or -1.
  int find(std::string_view property_name) const;
  /// "vertex" -> "vertex", "range_grid" -> "range_grid element" (for messages).
  std::string singular() const;
  /// "vertex" -> "vertices", "face" -> "faces", "range_grid" -> "range_grid elements".
  std::string plural() const;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  ///< first byte after the newline that ends "end_header"
  std::size_t data_line = 0;    ///< number of the first line after "end_header"
};

/// Parses the header at the start of bytes. Throws Error naming path, the line and what was
/// expected for anything that is not a well-formed PLY header.
PlyHeader parse_ply_header(const std::string& bytes, const std::string& path);

/// "ascii", "binary_little_endian" or "binary_big_endian".
const char* ply_encoding_name(PlyEncoding encoding);

}  // namespace infermod::detail
