#include "io/detail/ply_header.h"

#include <charconv>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"
#include "io/detail/text_scan.h"

namespace infermod::detail {

namespace {

bool parse_ply_type(std::string_view name, PlyType& type) {
  struct Alias {
    std::string_view name;
    PlyType type;
  };
  // The original names (char, uchar, ...) and the sized aliases later writers use.
  static constexpr Alias aliases[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& alias : aliases) {
    if (alias.name == name) {
      type = alias.type;
      return true;
    }
  }
  return false;
}

std::vector<std::string_view> split_tokens(const char* p, const char* end) {
  std::vector<std::string_view> tokens;
  for (auto token = next_token(p, end); !token.empty(); token = next_token(p, end)) tokens.push_back(token);
  return tokens;
}

/// Parses and checks the header's words one line at a time.
class HeaderParser {
 public:
  HeaderParser(const std::string& bytes, const std::string& path)
      : bytes_(bytes), path_(path), lines_(bytes.data(), bytes.data() + bytes.size()) {}

  PlyHeader parse() {
    check_magic();
    const char* begin;
    const char* end;
    while (true) {
      INFERMOD_CHECK(lines_.next(begin, end),
                     path_ << ": line " << lines_.line() << ": the header ends without an \"end_header\" line");
      line_ = lines_.line();
      tokens_ = split_tokens(begin, end);
      if (tokens_.empty() || tokens_[0] == "comment" || tokens_[0] == "obj_info") continue;
      if (tokens_[0] == "end_header") break;
      parse_line();
    }
    INFERMOD_CHECK(tokens_.size() == 1, where() << "expected nothing after \"end_header\"");
    INFERMOD_CHECK(have_format_, path_ << ": the header has no \"format\" line (expected e.g. \"format ascii 1.0\")");
    header_.data_offset = static_cast<std::size_t>(lines_.position() - bytes_.data());
    header_.data_line = line_ + 1;
    return std::move(header_);
  }

 private:
  std::string where() const { return path_ + ": line " + std::to_string(line_) + ": "; }

  void check_magic() {
    const char* begin;
    const char* end;
    const bool has_line = lines_.next(begin, end);
    line_ = 1;
    const auto tokens = has_line ? split_tokens(begin, end) : std::vector<std::string_view>();
    INFERMOD_CHECK(tokens.size() == 1 && tokens[0] == "ply",
                   where() << "expected \"ply\" as the first line; this is not a PLY file");
  }

  void parse_line() {
    const auto keyword = tokens_[0];
    if (keyword == "format") {
      parse_format();
    } else if (keyword == "element") {
      parse_element();
    } else if (keyword == "property") {
      parse_property();
    } else {
      INFERMOD_CHECK(false, where() << "unexpected header line starting with \"" << printable(keyword)
                                    << "\"; expected format, element, property, comment, obj_info or end_header");
    }
  }

  void parse_format() {
    INFERMOD_CHECK(!have_format_, where() << "a second \"format\" line");
    INFERMOD_CHECK(tokens_.size() == 3, where() << "expected \"format <ascii|binary_little_endian|binary_big_endian> 1.0\"");
    const auto name = tokens_[1];
    if (name == "ascii") {
      header_.encoding = PlyEncoding::Ascii;
    } else if (name == "binary_little_endian") {
      header_.encoding = PlyEncoding::BinaryLittleEndian;
    } else if (name == "binary_big_endian") {
      header_.encoding = PlyEncoding::BinaryBigEndian;
    } else {
      INFERMOD_CHECK(false, where() << "unknown format \"" << printable(name)
                                    << "\"; expected ascii, binary_little_endian or binary_big_endian");
    }
    // Only version 1.0 exists; "1" is accepted as the same thing.
    INFERMOD_CHECK(tokens_[2] == "1.0" || tokens_[2] == "1", where() << "unsupported PLY version \"" << printable(tokens_[2]) << "\"; expected 1.0");
    have_format_ = true;
  }

  // Names reach Python as str (the cloud's fields): bytes that are not UTF-8 would not decode there.
  void check_name(std::string_view name, const char* what) const {
    INFERMOD_CHECK(is_valid_utf8(name) && printable(name, 0) == name,
                   where() << what << " name \"" << printable(name) << "\" is not plain text");
  }

  void parse_element() {
    INFERMOD_CHECK(tokens_.size() == 3, where() << "expected \"element <name> <count>\"");
    PlyElement element;
    check_name(tokens_[1], "element");
    element.name = std::string(tokens_[1]);
    element.line = line_;
    const auto count = tokens_[2];
    INFERMOD_CHECK(count[0] != '-', where() << "element " << element.name << " has a negative count (" << printable(count) << ")");
    const auto result = std::from_chars(count.data(), count.data() + count.size(), element.count);
    INFERMOD_CHECK(result.ec == std::errc() && result.ptr == count.data() + count.size(),
                   where() << "expected a whole number as the count of element " << element.name << ", found \""
                           << printable(count) << "\"");
    for (const auto& other : header_.elements)
      INFERMOD_CHECK(other.name != element.name, where() << "a second element called " << element.name);
    header_.elements.push_back(std::move(element));
  }

  PlyType property_type(std::string_view name) const {
    PlyType type;
    INFERMOD_CHECK(parse_ply_type(name, type),
                   where() << "unknown property type \"" << printable(name)
                           << "\"; expected char, uchar, short, ushort, int, uint, float, double or int8 ... float64");
    return type;
  }

  void parse_property() {
    INFERMOD_CHECK(!header_.elements.empty(), where() << "a property before any \"element\" line");
    PlyProperty property;
    if (tokens_.size() >= 2 && tokens_[1] == "list") {
      INFERMOD_CHECK(tokens_.size() == 5, where() << "expected \"property list <count type> <item type> <name>\"");
      property.is_list = true;
      property.count_type = property_type(tokens_[2]);
      INFERMOD_CHECK(ply_type_is_integer(property.count_type),
                     where() << "the count type of list " << printable(tokens_[4]) << " must be an integer type, not " << printable(tokens_[2]));
      property.type = property_type(tokens_[3]);
      property.name = std::string(tokens_[4]);
    } else {
      INFERMOD_CHECK(tokens_.size() == 3, where() << "expected \"property <type> <name>\"");
      property.type = property_type(tokens_[1]);
      property.name = std::string(tokens_[2]);
    }
    check_name(property.name, "property");
    auto& element = header_.elements.back();
    INFERMOD_CHECK(element.find(property.name) < 0,
                   where() << "element " << element.name << " has a second property called " << property.name);
    element.properties.push_back(std::move(property));
  }

  const std::string& bytes_;
  const std::string& path_;
  LineCursor lines_;
  std::size_t line_ = 0;
  std::vector<std::string_view> tokens_;
  bool have_format_ = false;
  PlyHeader header_;
};

}  // namespace

std::size_t ply_type_size(PlyType type) {
  static constexpr std::size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return sizes[static_cast<int>(type)];
}

int PlyElement::find(std::string_view property_name) const {
  for (std::size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == property_name) return static_cast<int>(i);
  return -1;
}

std::string PlyElement::singular() const {
  if (name == "vertex" || name == "face") return name;
  return name + " element";
}

std::string PlyElement::plural() const {
  if (name == "vertex") return "vertices";
  if (name == "face") return "faces";
  return name + " elements";
}

PlyHeader parse_ply_header(const std::string& bytes, const std::string& path) {
  return HeaderParser(bytes, path).parse();
}

const char* ply_encoding_name(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::Ascii: return "ascii";
    case PlyEncoding::BinaryLittleEndian: return "binary_little_endian";
    case PlyEncoding::BinaryBigEndian: return "binary_big_endian";
  }
  return "unknown";
}

}  // namespace infermod::detail
