#include "infermod/io/ply.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"
#include "io/detail/file_bytes.h"
#include "io/detail/ply_header.h"
#include "io/detail/text_scan.h"

namespace infermod {
namespace {

using detail::PlyElement;
using detail::PlyHeader;
using detail::PlyProperty;
using detail::PlyType;

// ----------------------------------------------------------------------------------------------
// What the readers look for in the header

enum Role : int { kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kRoleCount };

int role_of(std::string_view name) {
  static constexpr std::string_view names[kRoleCount][2] = {
      {"x", ""},   {"y", ""},   {"z", ""},
      {"nx", ""},  {"ny", ""},  {"nz", ""},
      {"red", "diffuse_red"}, {"green", "diffuse_green"}, {"blue", "diffuse_blue"}};
  for (int r = 0; r < kRoleCount; ++r)
    if (name == names[r][0] || (!names[r][1].empty() && name == names[r][1])) return r;
  return -1;
}

/// Integer colors are fractions of their type's full scale; float colors are already 0..1.
float color_scale(PlyType type) {
  switch (type) {
    case PlyType::Float32:
    case PlyType::Float64: return 1.0f;
    case PlyType::Int16:
    case PlyType::UInt16: return 1.0f / 65535.0f;
    default: return 1.0f / 255.0f;
  }
}

struct VertexLayout {
  std::array<int, kRoleCount> property{};  ///< index into the vertex element's properties, or -1
  bool normals = false;
  bool colors = false;
  std::array<float, 3> color_scale{1.0f, 1.0f, 1.0f};

  /// For each property of the vertex element, the role it fills or -1.
  std::vector<int> roles_by_property(std::size_t property_count) const {
    std::vector<int> roles(property_count, -1);
    for (int r = 0; r < kRoleCount; ++r)
      if (property[r] >= 0) roles[static_cast<std::size_t>(property[r])] = r;
    return roles;
  }
};

VertexLayout vertex_layout(const PlyElement& element, const std::string& path) {
  VertexLayout layout;
  layout.property.fill(-1);
  for (std::size_t j = 0; j < element.properties.size(); ++j) {
    const auto& property = element.properties[j];
    const int role = role_of(property.name);
    if (role < 0) continue;
    INFERMOD_CHECK(!property.is_list || role > kZ,
                   path << ": line " << element.line << ": vertex property " << property.name
                        << " is a list; x, y and z must be scalar properties");
    // A list that happens to be called nx or red is no normal or color component: skip it.
    if (!property.is_list) layout.property[role] = static_cast<int>(j);
  }
  for (int r = kX; r <= kZ; ++r)
    INFERMOD_CHECK(layout.property[r] >= 0, path << ": line " << element.line << ": the vertex element has no "
                                                 << "xyz"[r] << " property; x, y and z are required");
  layout.normals = layout.property[kNx] >= 0 && layout.property[kNy] >= 0 && layout.property[kNz] >= 0;
  layout.colors = layout.property[kRed] >= 0 && layout.property[kGreen] >= 0 && layout.property[kBlue] >= 0;
  if (!layout.normals) layout.property[kNx] = layout.property[kNy] = layout.property[kNz] = -1;
  if (!layout.colors) layout.property[kRed] = layout.property[kGreen] = layout.property[kBlue] = -1;
  for (int c = 0; layout.colors && c < 3; ++c)
    layout.color_scale[c] = color_scale(element.properties[static_cast<std::size_t>(layout.property[kRed + c])].type);
  return layout;
}

/// Index of the face element's vertex index list, or -1 when it has none (then it is skipped).
int face_index_property(const PlyElement& element, const std::string& path) {
  int j = element.find("vertex_indices");
  if (j < 0) j = element.find("vertex_index");
  if (j < 0) return -1;
  const auto& property = element.properties[static_cast<std::size_t>(j)];
  INFERMOD_CHECK(property.is_list, path << ": line " << element.line << ": face property " << property.name
                                        << " must be a list of vertex indices");
  INFERMOD_CHECK(detail::ply_type_is_integer(property.type),
                 path << ": line " << element.line << ": the vertex indices of the faces must have an integer type");
  return j;
}

/// The state both body readers fill.
struct Target {
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  VertexLayout layout;
  int face_list = -1;
  PointCloud cloud;
  std::vector<std::int32_t> triangles;  ///< 3 per triangle

  std::int64_t vertex_count() const { return static_cast<std::int64_t>(vertex->count); }
  bool is_face_element(const PlyElement& e) const { return &e == face && face_list >= 0; }

  void allocate_vertices(std::uint64_t rows) {
    const auto n = static_cast<Eigen::Index>(rows);
    cloud.positions.resize(n, 3);
    if (layout.normals) cloud.normals.resize(n, 3);
    if (layout.colors) cloud.colors.resize(n, 3);
  }

  /// Stores vertex k from values indexed by Role; returns what is wrong with it or nullptr.
  const char* store_vertex(std::uint64_t k, const float* values) {
    const auto i = static_cast<Eigen::Index>(k);
    for (int c = 0; c < 3; ++c) cloud.positions(i, c) = values[kX + c];
    if (layout.normals) for (int c = 0; c < 3; ++c) cloud.normals(i, c) = values[kNx + c];
    if (layout.colors) for (int c = 0; c < 3; ++c) cloud.colors(i, c) = values[kRed + c];
    return bad_vertex(i);
  }

  /// Names what is wrong with the values of vertex i, or returns nullptr.
  const char* bad_vertex(Eigen::Index i) const {
    if (!cloud.positions.row(i).allFinite()) return "a NaN or infinite coordinate";
    if (layout.normals && !cloud.normals.row(i).allFinite()) return "a NaN or infinite normal";
    if (layout.colors && !cloud.colors.row(i).allFinite()) return "a NaN or infinite color";
    return nullptr;
  }

  /// Appends the fan triangulation of a polygon, one corner at a time.
  void add_corner(std::int64_t corner, std::int32_t index, std::int32_t& first, std::int32_t& previous) {
    if (corner == 0) first = index;
    if (corner >= 2) triangles.insert(triangles.end(), {first, previous, index});
    previous = index;
  }

  /// Integer colors become 0..1; out-of-range values are clamped (the cloud promises [0, 1]).
  void finish_colors() {
    if (!layout.colors) return;
    for (Eigen::Index i = 0; i < cloud.colors.rows(); ++i)
      for (int c = 0; c < 3; ++c)
        cloud.colors(i, c) = std::min(1.0f, std::max(0.0f, cloud.colors(i, c) * layout.color_scale[c]));
  }
};

Target make_target(const PlyHeader& header, const std::string& path) {
  Target target;
  for (const auto& element : header.elements) {
    if (element.name == "vertex") target.vertex = &element;
    if (element.name == "face") target.face = &element;
  }
  INFERMOD_CHECK(target.vertex, path << ": the header declares no \"element vertex\"; a point cloud needs one");
  target.layout = vertex_layout(*target.vertex, path);
  if (target.face) target.face_list = face_index_property(*target.face, path);
  // Faces hold int32 indices.
  INFERMOD_CHECK(target.face_list < 0 || target.vertex->count <= static_cast<std::uint64_t>(INT32_MAX),
                 path << ": line " << target.vertex->line << ": " << target.vertex->count
                      << " vertices are too many for a mesh (at most 2147483647)");
  return target;
}

/// Fewest bytes (binary) or tokens (ascii) one record of element can take: the basis of the
/// check that a header's counts fit in the file before anything is allocated.
std::size_t min_record_size(const PlyElement& element, int face_list, bool binary) {
  std::size_t size = 0;
  for (std::size_t j = 0; j < element.properties.size(); ++j) {
    const auto& p = element.properties[j];
    const std::size_t polygon_items = static_cast<int>(j) == face_list ? 3 : 0;
    if (binary) {
      size += p.is_list ? detail::ply_type_size(p.count_type) + polygon_items * detail::ply_type_size(p.type)
                        : detail::ply_type_size(p.type);
    } else {
      size += 1 + polygon_items;
    }
  }
  return size;
}

// ----------------------------------------------------------------------------------------------
// Binary bodies

template <bool Big>
float load_float(const char* p, PlyType type) {
  using detail::load_scalar;
  switch (type) {
    case PlyType::Int8: return static_cast<float>(load_scalar<std::int8_t>(p, Big));
    case PlyType::UInt8: return static_cast<float>(load_scalar<std::uint8_t>(p, Big));
    case PlyType::Int16: return static_cast<float>(load_scalar<std::int16_t>(p, Big));
    case PlyType::UInt16: return static_cast<float>(load_scalar<std::uint16_t>(p, Big));
    case PlyType::Int32: return static_cast<float>(load_scalar<std::int32_t>(p, Big));
    case PlyType::UInt32: return static_cast<float>(load_scalar<std::uint32_t>(p, Big));
    case PlyType::Float32: return load_scalar<float>(p, Big);
    case PlyType::Float64: return static_cast<float>(load_scalar<double>(p, Big));
  }
  return 0.0f;
}

float load_float(const char* p, PlyType type, bool big) { return big ? load_float<true>(p, type) : load_float<false>(p, type); }

/// Integer value (list counts, vertex indices); type is an integer type (checked in the header).
std::int64_t load_integer(const char* p, PlyType type, bool big) {
  using detail::load_scalar;
  switch (type) {
    case PlyType::Int8: return load_scalar<std::int8_t>(p, big);
    case PlyType::UInt8: return load_scalar<std::uint8_t>(p, big);
    case PlyType::Int16: return load_scalar<std::int16_t>(p, big);
    case PlyType::UInt16: return load_scalar<std::uint16_t>(p, big);
    case PlyType::Int32: return load_scalar<std::int32_t>(p, big);
    case PlyType::UInt32: return load_scalar<std::uint32_t>(p, big);
    default: return 0;
  }
}

struct Slot {
  std::size_t offset;
  PlyType type;
};

/// Decodes three properties of n fixed-size records into n rows of out. The common case of
/// little-endian float32 is a plain copy; the rest goes through a switch the branch predictor
/// learns after a few records.
template <bool Big>
void decode_triple(const char* base, std::size_t stride, std::size_t n, const std::array<Slot, 3>& s, float* out) {
  const bool all_float = s[0].type == PlyType::Float32 && s[1].type == PlyType::Float32 && s[2].type == PlyType::Float32;
  if (!Big && all_float && s[1].offset == s[0].offset + 4 && s[2].offset == s[0].offset + 8) {
    const char* p = base + s[0].offset;
    for (std::size_t i = 0; i < n; ++i, p += stride) std::memcpy(out + 3 * i, p, 3 * sizeof(float));
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const char* record = base + i * stride;
    for (int c = 0; c < 3; ++c) out[3 * i + c] = load_float<Big>(record + s[c].offset, s[c].type);
  }
}

class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, std::size_t offset, bool big, const std::string& path, Target& target)
      : data_(bytes.data()), size_(bytes.size()), pos_(offset), big_(big), path_(path), t_(target) {}

  void read(const PlyElement& element) {
    if (element.properties.empty()) return;  // takes no bytes, whatever its count
    bool fixed = true;
    for (const auto& p : element.properties) fixed = fixed && !p.is_list;
    if (&element == t_.vertex && fixed) {
      read_fixed_vertices(element);
    } else if (fixed && !t_.is_face_element(element)) {
      skip_fixed(element);
    } else {
      walk(element);
    }
  }

 private:
  std::size_t remaining() const { return size_ - pos_; }

  [[noreturn]] void truncated(const PlyElement& element, std::uint64_t complete) const {
    std::ostringstream os;
    os << path_ << ": truncated data: expected " << element.count << " " << element.plural() << ", but the file ends ";
    if (complete == 0) {
      os << "before the first " << element.singular();
    } else {
      os << "after " << element.singular() << " " << complete - 1;
    }
    os << " at byte " << size_;
    detail::throw_error(os.str());
  }

  void need(std::size_t bytes, const PlyElement& element, std::uint64_t k) const {
    if (remaining() < bytes) truncated(element, k);
  }

  std::size_t fixed_stride(const PlyElement& element, std::vector<std::size_t>* offsets) const {
    std::size_t stride = 0;
    for (const auto& p : element.properties) {
      if (offsets) offsets->push_back(stride);
      stride += detail::ply_type_size(p.type);
    }
    return stride;
  }

  void skip_fixed(const PlyElement& element) {
    const std::size_t stride = fixed_stride(element, nullptr);
    const std::uint64_t fit = remaining() / stride;
    if (element.count > fit) truncated(element, fit);
    pos_ += static_cast<std::size_t>(element.count) * stride;
  }

  /// The fast path: every record has the same size, so each property sits at a fixed offset.
  void read_fixed_vertices(const PlyElement& element) {
    std::vector<std::size_t> offsets;
    const std::size_t stride = fixed_stride(element, &offsets);
    const std::uint64_t fit = remaining() / stride;
    if (element.count > fit) truncated(element, fit);
    const auto n = static_cast<std::size_t>(element.count);
    t_.allocate_vertices(n);
    const char* base = data_ + pos_;
    auto slots = [&](int first_role) {
      std::array<Slot, 3> s;
      for (int c = 0; c < 3; ++c) {
        const auto j = static_cast<std::size_t>(t_.layout.property[first_role + c]);
        s[c] = Slot{offsets[j], element.properties[j].type};
      }
      return s;
    };
    auto decode = [&](int first_role, Points& out) {
      if (big_) {
        decode_triple<true>(base, stride, n, slots(first_role), out.data());
      } else {
        decode_triple<false>(base, stride, n, slots(first_role), out.data());
      }
    };
    decode(kX, t_.cloud.positions);
    if (t_.layout.normals) decode(kNx, t_.cloud.normals);
    if (t_.layout.colors) decode(kRed, t_.cloud.colors);
    const bool all_finite = t_.cloud.positions.allFinite() && (!t_.layout.normals || t_.cloud.normals.allFinite()) &&
                            (!t_.layout.colors || t_.cloud.colors.allFinite());
    for (std::size_t i = 0; !all_finite && i < n; ++i) {  // only to name the first bad vertex
      if (const char* what = t_.bad_vertex(static_cast<Eigen::Index>(i)))
        INFERMOD_CHECK(false, path_ << ": byte " << pos_ + i * stride << ": vertex " << i << " has " << what);
    }
    pos_ += n * stride;
  }

  /// Record by record, for elements with list properties (faces, range grids, odd vertices).
  void walk(const PlyElement& element) {
    const bool is_vertex = &element == t_.vertex;
    const bool is_face = t_.is_face_element(element);
    const std::vector<int> roles =
        is_vertex ? t_.layout.roles_by_property(element.properties.size()) : std::vector<int>(element.properties.size(), -1);
    // Records beyond what the file can hold will fail as truncated; never allocate for them.
    const std::uint64_t capacity =
        std::min<std::uint64_t>(element.count, remaining() / min_record_size(element, is_face ? t_.face_list : -1, true));
    if (is_vertex) t_.allocate_vertices(capacity);
    if (is_face) t_.triangles.reserve(t_.triangles.size() + 3 * capacity);
    std::array<float, kRoleCount> values{};
    for (std::uint64_t k = 0; k < element.count; ++k) {
      const std::size_t record = pos_;
      for (std::size_t j = 0; j < element.properties.size(); ++j) {
        const auto& p = element.properties[j];
        const std::size_t size = detail::ply_type_size(p.type);
        if (!p.is_list) {
          need(size, element, k);
          if (roles[j] >= 0) values[static_cast<std::size_t>(roles[j])] = load_float(data_ + pos_, p.type, big_);
          pos_ += size;
          continue;
        }
        need(detail::ply_type_size(p.count_type), element, k);
        const std::int64_t n = load_integer(data_ + pos_, p.count_type, big_);
        INFERMOD_CHECK(n >= 0, path_ << ": byte " << pos_ << ": " << element.singular() << " " << k
                                     << " has a negative length (" << n << ") for list " << p.name);
        pos_ += detail::ply_type_size(p.count_type);
        if (static_cast<std::uint64_t>(n) > remaining() / size) truncated(element, k);
        if (is_face && static_cast<int>(j) == t_.face_list) read_polygon(k, n, p.type);
        pos_ += static_cast<std::size_t>(n) * size;
      }
      if (is_vertex) {
        if (const char* what = t_.store_vertex(k, values.data()))
          INFERMOD_CHECK(false, path_ << ": byte " << record << ": vertex " << k << " has " << what);
      }
    }
  }

  /// The n indices at pos_ (already bounds-checked) of face k, fan-triangulated.
  void read_polygon(std::uint64_t k, std::int64_t n, PlyType type) {
    INFERMOD_CHECK(n >= 3, path_ << ": byte " << pos_ << ": face " << k << " has " << n
                                 << " vertex indices; a polygon needs at least 3");
    const std::size_t size = detail::ply_type_size(type);
    std::int32_t first = 0;
    std::int32_t previous = 0;
    for (std::int64_t c = 0; c < n; ++c) {
      const std::size_t at = pos_ + static_cast<std::size_t>(c) * size;
      const std::int64_t index = load_integer(data_ + at, type, big_);
      INFERMOD_CHECK(index >= 0 && index < t_.vertex_count(),
                     path_ << ": byte " << at << ": face " << k << " names vertex " << index
                           << ", out of range for the " << t_.vertex_count() << " vertices");
      t_.add_corner(c, static_cast<std::int32_t>(index), first, previous);
    }
  }

  const char* data_;
  std::size_t size_;
  std::size_t pos_;
  bool big_;
  const std::string& path_;
  Target& t_;
};

// ----------------------------------------------------------------------------------------------
// ASCII bodies: one record per line (blank lines tolerated), parsed with from_chars.

class AsciiReader {
 public:
  AsciiReader(const std::string& bytes, const PlyHeader& header, const std::string& path, Target& target)
      : end_(bytes.data() + bytes.size()),
        lines_(bytes.data() + header.data_offset, end_, header.data_line),
        path_(path),
        t_(target) {}

  void read(const PlyElement& element) {
    if (element.properties.empty()) return;  // takes no lines, whatever its count
    element_ = &element;
    const bool is_vertex = &element == t_.vertex;
    const bool is_face = t_.is_face_element(element);
    const std::vector<int> roles =
        is_vertex ? t_.layout.roles_by_property(element.properties.size()) : std::vector<int>(element.properties.size(), -1);
    // Each token takes at least one character and one separator (the very last may lack it).
    const std::size_t min_bytes = 2 * min_record_size(element, is_face ? t_.face_list : -1, false);
    const std::uint64_t capacity = std::min<std::uint64_t>(element.count, (remaining() + 1) / min_bytes);
    if (is_vertex) t_.allocate_vertices(capacity);
    if (is_face) t_.triangles.reserve(t_.triangles.size() + 3 * capacity);
    std::array<float, kRoleCount> values{};
    for (k_ = 0; k_ < element.count; ++k_) {
      const char* p;
      const char* end;
      next_record(p, end);
      for (std::size_t j = 0; j < element.properties.size(); ++j) {
        const auto& prop = element.properties[j];
        if (!prop.is_list) {
          if (roles[j] >= 0) {
            values[static_cast<std::size_t>(roles[j])] = parse_value(p, end, prop);
          } else {
            skip_token(p, end, prop);
          }
          continue;
        }
        const std::int64_t n = parse_length(p, end, prop);
        if (is_face && static_cast<int>(j) == t_.face_list) {
          read_polygon(p, end, n, prop);
        } else {
          for (std::int64_t i = 0; i < n; ++i) skip_token(p, end, prop);
        }
      }
      INFERMOD_CHECK(detail::is_blank_line(p, end), where() << element.singular() << " " << k_
                                                            << " has more values than its properties declare (extra \""
                                                            << printable(detail::next_token(p, end)) << "\")");
      if (is_vertex) {
        if (const char* what = t_.store_vertex(k_, values.data())) INFERMOD_CHECK(false, where() << "vertex " << k_ << " has " << what);
      }
    }
  }

  /// After the last element only blank lines may follow: more records mean a wrong count.
  void finish() {
    const char* p;
    const char* end;
    while (lines_.next(p, end)) {
      INFERMOD_CHECK(detail::is_blank_line(p, end),
                     path_ << ": line " << lines_.line()
                           << ": unexpected data after the last element; the header's element counts are too small");
    }
  }

 private:
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - lines_.position()); }
  std::string where() const { return path_ + ": line " + std::to_string(lines_.line()) + ": "; }

  void next_record(const char*& p, const char*& end) {
    while (lines_.next(p, end)) {
      if (!detail::is_blank_line(p, end)) return;
    }
    std::ostringstream os;
    os << path_ << ": truncated data: expected " << element_->count << " " << element_->plural() << ", but the file ends ";
    if (k_ == 0) {
      os << "before the first " << element_->singular();
    } else {
      os << "after " << element_->singular() << " " << k_ - 1;
    }
    os << " at line " << lines_.line();
    detail::throw_error(os.str());
  }

  [[noreturn]] void bad_token(const char* p, const char* end, const PlyProperty& prop, const char* expected) const {
    const auto token = detail::next_token(p, end);
    INFERMOD_CHECK(!token.empty(), where() << element_->singular() << " " << k_ << " has too few values: expected "
                                           << expected << " for property " << prop.name);
    INFERMOD_CHECK(false, where() << "expected " << expected << " for property " << prop.name << " of "
                                  << element_->singular() << " " << k_ << ", found \"" << printable(token) << "\"");
    std::abort();  // unreachable: the check above always throws
  }

  float parse_value(const char*& p, const char* end, const PlyProperty& prop) const {
    if (prop.type == PlyType::Float32) {
      float f;
      if (detail::parse_field(p, end, f)) return f;
    }
    // Doubles, integers, and floats too large for float32 (which become Inf and are reported).
    double d;
    if (!detail::parse_field(p, end, d)) bad_token(p, end, prop, "a number");
    return static_cast<float>(d);
  }

  void skip_token(const char*& p, const char* end, const PlyProperty& prop) const {
    const char* q = p;
    if (detail::next_token(q, end).empty()) bad_token(p, end, prop, "a value");
    p = q;
  }

  std::int64_t parse_length(const char*& p, const char* end, const PlyProperty& prop) const {
    std::int64_t n;
    if (!detail::parse_field(p, end, n)) bad_token(p, end, prop, "a whole number as the list length");
    INFERMOD_CHECK(n >= 0, where() << element_->singular() << " " << k_ << " has a negative length (" << n
                                   << ") for list " << prop.name);
    return n;
  }

  void read_polygon(const char*& p, const char* end, std::int64_t n, const PlyProperty& prop) {
    INFERMOD_CHECK(n >= 3, where() << "face " << k_ << " has " << n << " vertex indices; a polygon needs at least 3");
    std::int32_t first = 0;
    std::int32_t previous = 0;
    for (std::int64_t c = 0; c < n; ++c) {
      std::int64_t index;
      if (!detail::parse_field(p, end, index)) bad_token(p, end, prop, "a whole number as a vertex index");
      INFERMOD_CHECK(index >= 0 && index < t_.vertex_count(),
                     where() << "face " << k_ << " names vertex " << index << ", out of range for the "
                             << t_.vertex_count() << " vertices");
      t_.add_corner(c, static_cast<std::int32_t>(index), first, previous);
    }
  }

  const char* end_;
  detail::LineCursor lines_;
  const std::string& path_;
  Target& t_;
  const PlyElement* element_ = nullptr;
  std::uint64_t k_ = 0;
};

Faces to_faces(const std::vector<std::int32_t>& triangles) {
  Faces faces(static_cast<Eigen::Index>(triangles.size() / 3), 3);
  if (!triangles.empty()) std::memcpy(faces.data(), triangles.data(), triangles.size() * sizeof(std::int32_t));
  return faces;
}

// ----------------------------------------------------------------------------------------------
// Writing

std::string header_text(const PointCloud& cloud, const Faces& faces, PlyEncoding encoding) {
  std::ostringstream os;
  os << "ply\nformat " << detail::ply_encoding_name(encoding) << " 1.0\ncomment written by infermod\n";
  os << "element vertex " << cloud.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (cloud.has_normals()) os << "property float nx\nproperty float ny\nproperty float nz\n";
  if (cloud.has_colors()) os << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (faces.rows() > 0) os << "element face " << faces.rows() << "\nproperty list uchar int vertex_indices\n";
  os << "end_header\n";
  return os.str();
}

std::uint8_t color_byte(float c) { return static_cast<std::uint8_t>(std::lround(std::min(1.0f, std::max(0.0f, c)) * 255.0f)); }

template <typename T>
char* put_binary(char* out, T value, bool big) {
  std::memcpy(out, &value, sizeof(T));
  if (big) std::reverse(out, out + sizeof(T));
  return out + sizeof(T);
}

void append_binary_body(std::string& out, const PointCloud& cloud, const Faces& faces, bool big) {
  const std::size_t n = cloud.size();
  const std::size_t vertex_size = 12 + (cloud.has_normals() ? 12 : 0) + (cloud.has_colors() ? 3 : 0);
  const std::size_t start = out.size();
  out.resize(start + n * vertex_size + static_cast<std::size_t>(faces.rows()) * 13);
  char* w = out.data() + start;
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    for (int c = 0; c < 3; ++c) w = put_binary(w, cloud.positions(r, c), big);
    if (cloud.has_normals()) for (int c = 0; c < 3; ++c) w = put_binary(w, cloud.normals(r, c), big);
    if (cloud.has_colors()) for (int c = 0; c < 3; ++c) *w++ = static_cast<char>(color_byte(cloud.colors(r, c)));
  }
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    *w++ = 3;
    for (int c = 0; c < 3; ++c) w = put_binary(w, faces(f, c), big);
  }
}

template <typename T>
void append_text(std::string& out, T value, char separator) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);  // shortest round-trip form
  out.append(buffer, result.ptr);
  out.push_back(separator);
}

void append_ascii_body(std::string& out, const PointCloud& cloud, const Faces& faces) {
  out.reserve(out.size() + cloud.size() * 40 + static_cast<std::size_t>(faces.rows()) * 24);
  for (Eigen::Index i = 0; i < cloud.positions.rows(); ++i) {
    for (int c = 0; c < 3; ++c) append_text(out, cloud.positions(i, c), ' ');
    if (cloud.has_normals()) for (int c = 0; c < 3; ++c) append_text(out, cloud.normals(i, c), ' ');
    if (cloud.has_colors()) for (int c = 0; c < 3; ++c) append_text(out, static_cast<int>(color_byte(cloud.colors(i, c))), ' ');
    out.back() = '\n';
  }
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    out += "3 ";
    for (int c = 0; c < 3; ++c) append_text(out, faces(f, c), c == 2 ? '\n' : ' ');
  }
}

void check_writable(const std::string& path, const PointCloud& cloud, const Faces& faces) {
  validate_point_cloud(cloud, path.c_str());
  for (Eigen::Index i = 0; i < cloud.colors.rows(); ++i)
    INFERMOD_CHECK(cloud.colors.row(i).allFinite(), path << ": color " << i << " is NaN or infinite");
  const auto n = cloud.positions.rows();
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      INFERMOD_CHECK(faces(f, c) >= 0 && faces(f, c) < n,
                     path << ": face " << f << " names vertex " << faces(f, c) << " but there are " << n << " points");
}

}  // namespace

CloudFile read_ply(const std::string& path) {
  const std::string bytes = detail::read_file_bytes(path);
  const PlyHeader header = detail::parse_ply_header(bytes, path);
  Target target = make_target(header, path);
  if (header.encoding == PlyEncoding::Ascii) {
    AsciiReader reader(bytes, header, path, target);
    for (const auto& element : header.elements) reader.read(element);
    reader.finish();
  } else {
    // Bytes after the last element are tolerated: some writers pad their files.
    BinaryReader reader(bytes, header.data_offset, header.encoding == PlyEncoding::BinaryBigEndian, path, target);
    for (const auto& element : header.elements) reader.read(element);
  }
  target.finish_colors();

  CloudFile file;
  file.cloud = std::move(target.cloud);
  file.faces = to_faces(target.triangles);
  file.info.format = std::string("ply ") + detail::ply_encoding_name(header.encoding);
  for (const auto& property : target.vertex->properties) file.info.fields.push_back(property.name);
  return file;
}

void write_ply(const std::string& path, const PointCloud& cloud, const Faces& faces, PlyEncoding encoding) {
  check_writable(path, cloud, faces);
  std::string out = header_text(cloud, faces, encoding);
  if (encoding == PlyEncoding::Ascii) {
    append_ascii_body(out, cloud, faces);
  } else {
    append_binary_body(out, cloud, faces, encoding == PlyEncoding::BinaryBigEndian);
  }
  detail::write_file_bytes(path, out);
}

}  // namespace infermod
