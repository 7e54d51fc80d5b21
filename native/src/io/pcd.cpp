#include "infermod/io/pcd.h"

#include <lzf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"
#include "io/detail/file_bytes.h"

namespace infermod {
namespace {

// ---------------------------------------------------------------------------------------------
// Header

struct PcdField {
  std::string name;
  std::size_t size = 0;   // bytes of one element
  char type = 'F';        // 'F' float, 'I' signed, 'U' unsigned
  std::size_t count = 1;  // elements per point
  std::size_t bytes() const { return size * count; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0;
  std::size_t height = 0;
  std::size_t points = 0;
  std::optional<Eigen::Vector3f> viewpoint;
  Eigen::Vector4f orientation{1, 0, 0, 0};  // VIEWPOINT qw qx qy qz
  std::string data;             // "ascii", "binary" or "binary_compressed"
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t data_line = 0;    // line number of the DATA line (ascii messages count from it)
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::size_t parse_count(const std::string& path, std::size_t line, std::string_view key, std::string_view word) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
  INFERMOD_CHECK(r.ec == std::errc() && r.ptr == word.data() + word.size(),
                 path << ": line " << line << ": " << key << " expects a non-negative integer, found '" << printable(word) << "'");
  return static_cast<std::size_t>(v);
}

float parse_header_float(const std::string& path, std::size_t line, std::string_view word) {
  float v = 0;
  const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
  INFERMOD_CHECK(r.ec == std::errc() && r.ptr == word.data() + word.size() && std::isfinite(v),
                 path << ": line " << line << ": VIEWPOINT expects 7 numbers, found '" << printable(word) << "'");
  return v;
}

constexpr std::size_t kMaxFieldCount = std::size_t{1} << 20;

void check_field_types(const std::string& path, const PcdHeader& h) {
  for (const auto& f : h.fields) {
    const bool ok = f.type == 'F' ? (f.size == 4 || f.size == 8)
                                  : (f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    INFERMOD_CHECK(ok, path << ": field '" << printable(f.name) << "' has TYPE " << f.type << " SIZE " << f.size
                            << "; expected TYPE F with SIZE 4 or 8, or TYPE I/U with SIZE 1, 2, 4 or 8");
    INFERMOD_CHECK(f.count >= 1, path << ": field '" << printable(f.name) << "' has COUNT 0");
    // Descriptor fields hold a few hundred values (SHOT: 352); a count far beyond any would only
    // make the reader lay out columns for values the file cannot hold.
    INFERMOD_CHECK(f.count <= kMaxFieldCount, path << ": field '" << printable(f.name) << "' has COUNT " << f.count
                                                   << "; at most " << kMaxFieldCount << " values per field are read");
  }
}

// Key lines before DATA. Unknown keys are ignored, as PCL does, so that newer writers stay readable.
PcdHeader parse_header(const std::string& path, const std::string& bytes) {
  PcdHeader h;
  bool have_fields = false, have_size = false, have_type = false, have_width = false, have_height = false,
       have_points = false;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  std::size_t pos = 0, line_no = 0;
  while (pos < bytes.size()) {
    const std::size_t eol = std::min(bytes.find('\n', pos), bytes.size());
    const std::string_view line(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const auto words = split_words(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string_view key = words[0];
    const std::size_t n = words.size() - 1;
    if (key == "VERSION") {
    } else if (key == "FIELDS" || key == "COLUMNS") {  // COLUMNS: the v0.5 spelling
      INFERMOD_CHECK(n > 0, path << ": line " << line_no << ": FIELDS lists no fields");
      for (std::size_t i = 1; i <= n; ++i) {
        // Field names reach Python as str: bytes that are not UTF-8 would not decode there.
        INFERMOD_CHECK(is_valid_utf8(words[i]) && printable(words[i], 0) == words[i],
                       path << ": line " << line_no << ": field name '" << printable(words[i]) << "' is not plain text");
        h.fields.push_back({std::string(words[i]), 0, 'F', 1});
      }
      have_fields = true;
    } else if (key == "SIZE") {
      for (std::size_t i = 1; i <= n; ++i) sizes.push_back(parse_count(path, line_no, key, words[i]));
      have_size = true;
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i <= n; ++i) {
        INFERMOD_CHECK(words[i] == "F" || words[i] == "I" || words[i] == "U",
                       path << ": line " << line_no << ": TYPE expects F, I or U, found '" << printable(words[i]) << "'");
        types.push_back(words[i][0]);
      }
      have_type = true;
    } else if (key == "COUNT") {
      for (std::size_t i = 1; i <= n; ++i) counts.push_back(parse_count(path, line_no, key, words[i]));
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      INFERMOD_CHECK(n == 1, path << ": line " << line_no << ": " << key << " expects one integer, found " << n << " values");
      const std::size_t v = parse_count(path, line_no, key, words[1]);
      if (key == "WIDTH") h.width = v, have_width = true;
      if (key == "HEIGHT") h.height = v, have_height = true;
      if (key == "POINTS") h.points = v, have_points = true;
    } else if (key == "VIEWPOINT") {
      INFERMOD_CHECK(n == 7, path << ": line " << line_no << ": VIEWPOINT expects 7 numbers (tx ty tz qw qx qy qz), found " << n);
      h.viewpoint = Eigen::Vector3f(parse_header_float(path, line_no, words[1]), parse_header_float(path, line_no, words[2]),
                                    parse_header_float(path, line_no, words[3]));
      for (int q = 0; q < 4; ++q) h.orientation[q] = parse_header_float(path, line_no, words[4 + q]);
    } else if (key == "DATA") {
      INFERMOD_CHECK(n == 1 && (words[1] == "ascii" || words[1] == "binary" || words[1] == "binary_compressed"),
                     path << ": line " << line_no << ": DATA expects ascii, binary or binary_compressed");
      h.data = std::string(words[1]);
      h.data_offset = std::min(pos, bytes.size());
      h.data_line = line_no;
      break;
    }
  }
  INFERMOD_CHECK(!h.data.empty(), path << ": not a PCD file: no DATA line in the header");
  const char* missing = !have_fields ? "FIELDS" : !have_size ? "SIZE" : !have_type ? "TYPE" : !have_width ? "WIDTH"
                        : !have_height ? "HEIGHT" : nullptr;
  INFERMOD_CHECK(missing == nullptr, path << ": PCD header lacks the " << missing << " line");
  const std::size_t nf = h.fields.size();
  INFERMOD_CHECK(sizes.size() == nf, path << ": SIZE has " << sizes.size() << " entries for " << nf << " FIELDS");
  INFERMOD_CHECK(types.size() == nf, path << ": TYPE has " << types.size() << " entries for " << nf << " FIELDS");
  INFERMOD_CHECK(counts.empty() || counts.size() == nf, path << ": COUNT has " << counts.size() << " entries for " << nf << " FIELDS");
  for (std::size_t i = 0; i < nf; ++i) {
    h.fields[i].size = sizes[i];
    h.fields[i].type = types[i];
    if (!counts.empty()) h.fields[i].count = counts[i];
  }
  check_field_types(path, h);
  INFERMOD_CHECK(h.height == 0 || h.width <= std::numeric_limits<std::size_t>::max() / h.height,
                 path << ": WIDTH " << h.width << " x HEIGHT " << h.height << " overflows");
  if (!have_points) h.points = h.width * h.height;  // v0.5 files may omit POINTS
  INFERMOD_CHECK(h.points == h.width * h.height,
                 path << ": POINTS " << h.points << " differs from WIDTH " << h.width << " x HEIGHT " << h.height);
  return h;
}

// ---------------------------------------------------------------------------------------------
// Field layout: where each value we keep lives in the (decompressed) data.

enum class Target { X, Y, Z, NX, NY, NZ, Rgb };

struct Slot {
  Target target;
  char type;
  std::size_t size;
  std::size_t offset;  // bytes from the start of the data block to point 0's value
  std::size_t stride;  // bytes between consecutive points' values
};

std::size_t field_index(const PcdHeader& h, const std::string& path, const char* name) {
  std::size_t found = h.fields.size();
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    if (h.fields[i].name != name) continue;
    INFERMOD_CHECK(found == h.fields.size(), path << ": field '" << name << "' appears twice in FIELDS");
    found = i;
  }
  return found;
}

struct Layout {
  std::vector<Slot> slots;
  bool normals = false;
  bool colors = false;
  std::size_t point_bytes = 0;
};

// Binary data is row-major (one record per point); binary_compressed is column-major, each
// field's values for all points stored together. Both reduce to an offset and stride per field.
Layout make_layout(const std::string& path, const PcdHeader& h, bool column_major) {
  Layout layout;
  std::vector<std::size_t> starts;
  for (const auto& f : h.fields) {
    starts.push_back(layout.point_bytes);
    layout.point_bytes += f.bytes();
  }
  auto add = [&](std::size_t i, Target t) {
    const auto& f = h.fields[i];
    INFERMOD_CHECK(f.count == 1, path << ": field '" << f.name << "' has COUNT " << f.count << "; expected 1");
    const std::size_t offset = column_major ? starts[i] * h.points : starts[i];
    const std::size_t stride = column_major ? f.size : layout.point_bytes;
    layout.slots.push_back({t, f.type, f.size, offset, stride});
  };
  const char* xyz[3] = {"x", "y", "z"};
  const Target xyz_t[3] = {Target::X, Target::Y, Target::Z};
  for (int c = 0; c < 3; ++c) {
    const std::size_t i = field_index(h, path, xyz[c]);
    INFERMOD_CHECK(i < h.fields.size(), path << ": PCD FIELDS lack '" << xyz[c] << "' (x y z are required)");
    add(i, xyz_t[c]);
  }
  const std::size_t nx = field_index(h, path, "normal_x"), ny = field_index(h, path, "normal_y"),
                    nz = field_index(h, path, "normal_z");
  // A partial normal (say normal_x alone) is not a normal; such fields are skipped like any other.
  if (nx < h.fields.size() && ny < h.fields.size() && nz < h.fields.size()) {
    add(nx, Target::NX), add(ny, Target::NY), add(nz, Target::NZ);
    layout.normals = true;
  }
  std::size_t rgb = field_index(h, path, "rgb");
  if (rgb == h.fields.size()) rgb = field_index(h, path, "rgba");
  if (rgb < h.fields.size()) {
    const auto& f = h.fields[rgb];
    INFERMOD_CHECK(f.size == 4, path << ": field '" << f.name << "' has SIZE " << f.size << "; expected a packed 4-byte color");
    add(rgb, Target::Rgb);
    layout.colors = true;
  }
  return layout;
}

// ---------------------------------------------------------------------------------------------
// Values

// A numeric field as float. PCD is always little-endian on disk (PCL writes host order, and
// every machine it runs on is little-endian).
inline float load_number(const char* p, char type, std::size_t size) {
  switch (type) {
    case 'F':
      if (size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, p, 8);
        return static_cast<float>(v);
      }
    case 'I':
      switch (size) {
        case 1: return static_cast<float>(static_cast<std::int8_t>(*p));
        case 2: { std::int16_t v; std::memcpy(&v, p, 2); return static_cast<float>(v); }
        case 4: { std::int32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
        default: { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<float>(v); }
      }
    default:
      switch (size) {
        case 1: return static_cast<float>(static_cast<std::uint8_t>(*p));
        case 2: { std::uint16_t v; std::memcpy(&v, p, 2); return static_cast<float>(v); }
        case 4: { std::uint32_t v; std::memcpy(&v, p, 4); return static_cast<float>(v); }
        default: { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<float>(v); }
      }
  }
}

inline void unpack_rgb(std::uint32_t packed, float* rgb) {
  rgb[0] = static_cast<float>((packed >> 16) & 0xFFu) / 255.0f;
  rgb[1] = static_cast<float>((packed >> 8) & 0xFFu) / 255.0f;
  rgb[2] = static_cast<float>(packed & 0xFFu) / 255.0f;
}

// Collects points, dropping NaN ones as they arrive so that no second compaction pass is needed.
class PointSink {
 public:
  PointSink(const std::string& path, CloudFile& out, const Layout& layout, std::size_t points)
      : path_(path), out_(out) {
    const auto n = static_cast<Eigen::Index>(points);
    out_.cloud.positions.resize(n, 3);
    if (layout.normals) out_.cloud.normals.resize(n, 3);
    if (layout.colors) out_.cloud.colors.resize(n, 3);
  }

  // values: x y z [nx ny nz]; where describes the point for messages.
  template <typename Where>
  void add(const float* v, bool has_normal, const float* rgb, Where where) {
    const int nv = has_normal ? 6 : 3;
    bool nan = false;
    for (int i = 0; i < nv; ++i) {
      if (std::isnan(v[i])) nan = true;
      else if (std::isinf(v[i])) fail_inf(i, where);
    }
    if (nan) {
      ++out_.info.dropped_invalid;
      return;
    }
    float* p = out_.cloud.positions.data() + 3 * kept_;
    p[0] = v[0], p[1] = v[1], p[2] = v[2];
    if (has_normal) std::memcpy(out_.cloud.normals.data() + 3 * kept_, v + 3, 3 * sizeof(float));
    if (rgb) std::memcpy(out_.cloud.colors.data() + 3 * kept_, rgb, 3 * sizeof(float));
    ++kept_;
  }

  void finish() {
    const auto n = static_cast<Eigen::Index>(kept_);
    out_.cloud.positions.conservativeResize(n, 3);
    if (out_.cloud.has_normals()) out_.cloud.normals.conservativeResize(n, 3);
    if (out_.cloud.has_colors()) out_.cloud.colors.conservativeResize(n, 3);
  }

 private:
  template <typename Where>
  [[noreturn]] void fail_inf(int component, Where where) {
    static const char* names[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
    detail::throw_error(path_ + ": " + where() + ": " + names[component] + " is infinite");
  }

  const std::string& path_;
  CloudFile& out_;
  std::size_t kept_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Bodies

// The common case (every kept field a 4-byte float or packed color) without the per-value type
// switch: about twice as fast as the general loop.
template <bool Normals, bool Colors, typename Where>
void read_float_records(const char* data, std::size_t points, const Layout& layout, PointSink& sink, Where where) {
  std::size_t offset[7], stride[7];
  for (const Slot& s : layout.slots) {
    offset[static_cast<int>(s.target)] = s.offset;
    stride[static_cast<int>(s.target)] = s.stride;
  }
  float v[6] = {0, 0, 0, 0, 0, 0};
  float rgb[3];
  for (std::size_t i = 0; i < points; ++i) {
    for (int k = 0; k < (Normals ? 6 : 3); ++k) std::memcpy(&v[k], data + offset[k] + i * stride[k], 4);
    if (Colors) {
      std::uint32_t packed;
      std::memcpy(&packed, data + offset[6] + i * stride[6], 4);
      unpack_rgb(packed, rgb);
    }
    sink.add(v, Normals, Colors ? rgb : nullptr, [&] { return where(i); });
  }
}

void read_binary_block(const std::string& path, const char* data, const PcdHeader& h, const Layout& layout,
                       bool compressed, std::size_t block_offset, CloudFile& out) {
  PointSink sink(path, out, layout, h.points);
  auto where = [&](std::size_t i) {
    std::ostringstream m;
    m << "point " << i << " (" << (compressed ? "decompressed data offset " : "byte offset ")
      << block_offset + layout.slots[0].offset + i * layout.slots[0].stride << ")";
    return m.str();
  };
  const bool all_float = std::all_of(layout.slots.begin(), layout.slots.end(), [](const Slot& s) {
    return s.size == 4 && (s.type == 'F' || s.target == Target::Rgb);
  });
  if (all_float) {
    if (layout.normals && layout.colors) read_float_records<true, true>(data, h.points, layout, sink, where);
    else if (layout.normals) read_float_records<true, false>(data, h.points, layout, sink, where);
    else if (layout.colors) read_float_records<false, true>(data, h.points, layout, sink, where);
    else read_float_records<false, false>(data, h.points, layout, sink, where);
    sink.finish();
    return;
  }
  float v[6] = {0, 0, 0, 0, 0, 0};
  float rgb[3];
  for (std::size_t i = 0; i < h.points; ++i) {
    for (const Slot& s : layout.slots) {
      const char* p = data + s.offset + i * s.stride;
      if (s.target == Target::Rgb) {
        std::uint32_t packed;
        std::memcpy(&packed, p, 4);
        unpack_rgb(packed, rgb);
      } else {
        v[static_cast<int>(s.target)] = load_number(p, s.type, s.size);
      }
    }
    sink.add(v, layout.normals, layout.colors ? rgb : nullptr, [&] { return where(i); });
  }
  sink.finish();
}

void read_binary(const std::string& path, const std::string& bytes, const PcdHeader& h, CloudFile& out) {
  const Layout layout = make_layout(path, h, false);
  const std::size_t available = bytes.size() - h.data_offset;
  INFERMOD_CHECK(layout.point_bytes == 0 || h.points <= available / layout.point_bytes,
                 path << ": truncated: " << h.points << " points of " << layout.point_bytes << " bytes need "
                      << "more than the " << available << " bytes after the header (byte offset " << h.data_offset << ")");
  read_binary_block(path, bytes.data() + h.data_offset, h, layout, false, h.data_offset, out);
}

// LZF expands a 3-byte back-reference to at most 264 bytes, so no valid stream decompresses to
// more than ~88 times its size; larger claims are corrupt and are refused before allocating.
constexpr std::size_t kMaxLzfRatio = 90;

void read_binary_compressed(const std::string& path, const std::string& bytes, const PcdHeader& h, CloudFile& out) {
  const Layout layout = make_layout(path, h, true);
  const std::size_t start = h.data_offset;
  if (h.points == 0 && bytes.size() - start < 8) {
    PointSink(path, out, layout, 0).finish();
    return;
  }
  INFERMOD_CHECK(bytes.size() - start >= 8, path << ": truncated: expected the 8-byte compressed/uncompressed size pair at byte offset " << start);
  const auto compressed = detail::load_scalar<std::uint32_t>(bytes.data() + start, false);
  const auto uncompressed = detail::load_scalar<std::uint32_t>(bytes.data() + start + 4, false);
  const std::size_t expected = h.points * layout.point_bytes;
  INFERMOD_CHECK(layout.point_bytes == 0 || h.points <= std::numeric_limits<std::uint32_t>::max() / layout.point_bytes,
                 path << ": " << h.points << " points of " << layout.point_bytes << " bytes exceed the 4 GiB binary_compressed limit");
  INFERMOD_CHECK(uncompressed == expected, path << ": byte offset " << start + 4 << ": uncompressed size " << uncompressed
                                                << " differs from the " << expected << " bytes that " << h.points
                                                << " points of " << layout.point_bytes << " bytes need");
  INFERMOD_CHECK(compressed <= bytes.size() - start - 8,
                 path << ": truncated: compressed size " << compressed << " at byte offset " << start << " but only "
                      << bytes.size() - start - 8 << " bytes follow");
  INFERMOD_CHECK(expected <= std::size_t{compressed} * kMaxLzfRatio + 64,
                 path << ": byte offset " << start << ": " << compressed << " compressed bytes cannot hold "
                      << expected << " bytes of LZF data");
  std::string payload(expected, '\0');
  if (expected > 0) {
    const unsigned got = lzf_decompress(bytes.data() + start + 8, compressed, payload.data(), static_cast<unsigned>(expected));
    INFERMOD_CHECK(got == expected, path << ": LZF decompression of the " << compressed << " bytes at byte offset "
                                         << start + 8 << " failed (" << (got == 0 ? "corrupt stream" : "short output: ")
                                         << (got == 0 ? "" : std::to_string(got) + " of " + std::to_string(expected) + " bytes") << ")");
  }
  read_binary_block(path, payload.data(), h, layout, true, 0, out);
}

// One ascii value into the slot's target. Packed colors are written by PCL as the uint32
// integer even when TYPE is F; a token with a fraction or exponent is taken as the float whose
// bits hold the color (older writers).
bool parse_ascii_rgb(std::string_view w, std::uint32_t& packed) {
  const char* end = w.data() + w.size();
  std::uint64_t u = 0;
  auto r = std::from_chars(w.data(), end, u);
  if (r.ec == std::errc() && r.ptr == end && u <= 0xFFFFFFFFu) {
    packed = static_cast<std::uint32_t>(u);
    return true;
  }
  float f = 0;
  r = std::from_chars(w.data(), end, f);
  if (r.ec != std::errc() || r.ptr != end) return false;
  std::memcpy(&packed, &f, 4);
  return true;
}

bool parse_ascii_number(std::string_view w, float& v) {
  const char* b = w.data();
  const char* end = b + w.size();
  if (b < end && *b == '+') ++b;
  const auto r = std::from_chars(b, end, v);
  if (r.ec == std::errc::result_out_of_range) {  // denormals and huge values: fall back to double
    double d = 0;
    const auto rd = std::from_chars(b, end, d);
    if (rd.ptr != end) return false;
    // Beyond even double from_chars leaves d untouched (0); strtod gives inf there, which the
    // caller reports, instead of a silent 0 (1e400). An underflow becomes 0, as it should.
    if (rd.ec == std::errc::result_out_of_range) d = std::strtod(std::string(b, end).c_str(), nullptr);
    v = static_cast<float>(d);
    return true;
  }
  return r.ec == std::errc() && r.ptr == end;
}

void read_ascii(const std::string& path, const std::string& bytes, const PcdHeader& h, CloudFile& out) {
  const Layout layout = make_layout(path, h, false);
  // Map every value column of a line (COUNT expanded) to a target, or -1 to skip it.
  std::vector<int> column_target;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    int target = -1;
    const std::string& name = h.fields[f].name;
    const char* names[7] = {"x", "y", "z", "normal_x", "normal_y", "normal_z", nullptr};
    for (int t = 0; t < 6; ++t) {
      if (name == names[t] && (t < 3 || layout.normals)) target = t;
    }
    if (layout.colors && (name == "rgb" || (name == "rgba" && field_index(h, path, "rgb") == h.fields.size())))
      target = static_cast<int>(Target::Rgb);
    for (std::size_t c = 0; c < h.fields[f].count; ++c) column_target.push_back(target);
  }
  const std::size_t columns = column_target.size();
  const std::size_t available = bytes.size() - h.data_offset;
  // Each value needs at least a digit and a separator; refuse counts the file cannot hold.
  INFERMOD_CHECK(h.points <= available / (2 * columns) + 1,
                 path << ": truncated: " << h.points << " points of " << columns << " values cannot fit in the "
                      << available << " bytes after line " << h.data_line);
  PointSink sink(path, out, layout, h.points);
  std::size_t pos = h.data_offset, line_no = h.data_line, read = 0;
  float v[6] = {0, 0, 0, 0, 0, 0};
  float rgb[3];
  while (read < h.points) {
    INFERMOD_CHECK(pos < bytes.size(), path << ": truncated: found " << read << " of " << h.points << " points after line " << h.data_line);
    const std::size_t eol = std::min(bytes.find('\n', pos), bytes.size());
    const std::string_view line(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const auto words = split_words(line);
    if (words.empty() || words[0][0] == '#') continue;
    INFERMOD_CHECK(words.size() == columns,
                   path << ": line " << line_no << ": expected " << columns << " values, found " << words.size());
    for (std::size_t c = 0; c < columns; ++c) {
      const int t = column_target[c];
      if (t < 0) continue;
      if (t == static_cast<int>(Target::Rgb)) {
        std::uint32_t packed = 0;
        INFERMOD_CHECK(parse_ascii_rgb(words[c], packed),
                       path << ": line " << line_no << ": expected a packed color in column " << c + 1 << ", found '" << printable(words[c]) << "'");
        unpack_rgb(packed, rgb);
      } else {
        INFERMOD_CHECK(parse_ascii_number(words[c], v[t]),
                       path << ": line " << line_no << ": expected a number in column " << c + 1 << ", found '" << printable(words[c]) << "'");
        // A literal inf is the point check's to report; a number too large for a float is an error here.
        INFERMOD_CHECK(!std::isinf(v[t]) || words[c].find_first_of("iI") != std::string_view::npos,
                       path << ": line " << line_no << ": column " << c + 1 << " is " << printable(words[c])
                            << ", beyond the range of a 32-bit float");
      }
    }
    sink.add(v, layout.normals, layout.colors ? rgb : nullptr, [&] { return "line " + std::to_string(line_no); });
    ++read;
  }
  sink.finish();
}

// ---------------------------------------------------------------------------------------------
// Writing

std::uint32_t pack_rgb(const float* c) {
  auto byte = [](float v) {
    const float clamped = std::min(1.0f, std::max(0.0f, v));
    return static_cast<std::uint32_t>(std::lround(clamped * 255.0f));
  };
  return (byte(c[0]) << 16) | (byte(c[1]) << 8) | byte(c[2]);
}

void append_float(std::string& s, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest text that reads back exactly
  s.append(buf, r.ptr);
}

// width x height points; orientation is VIEWPOINT's qw qx qy qz.
std::string pcd_header(const PointCloud& cloud, const char* data, std::size_t width, std::size_t height,
                       const Eigen::Vector4f& orientation) {
  const bool n = cloud.has_normals(), c = cloud.has_colors();
  const int nf = 3 + (n ? 3 : 0) + (c ? 1 : 0);
  auto repeat = [nf](const char* word) {
    std::string s;
    for (int i = 0; i < nf; ++i) s += std::string(" ") + word;
    return s;
  };
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z" << (n ? " normal_x normal_y normal_z" : "")
    << (c ? " rgb" : "") << "\nSIZE" << repeat("4") << "\nTYPE" << repeat("F") << "\nCOUNT" << repeat("1")
    << "\nWIDTH " << width << "\nHEIGHT " << height << "\nVIEWPOINT ";
  const Eigen::Vector3f vp = cloud.viewpoint.value_or(Eigen::Vector3f::Zero());
  std::string s = h.str();
  for (int c = 0; c < 3; ++c) append_float(s, vp[c]), s += ' ';
  for (int q = 0; q < 4; ++q) append_float(s, orientation[q]), s += q < 3 ? " " : "";
  s += "\nPOINTS " + std::to_string(cloud.size()) + "\nDATA " + data + "\n";
  return s;
}

// The values of point i in FIELDS order, color as the float whose bits are the packed rgb.
int point_values(const PointCloud& cloud, Eigen::Index i, float* v) {
  int k = 0;
  for (int c = 0; c < 3; ++c) v[k++] = cloud.positions(i, c);
  if (cloud.has_normals())
    for (int c = 0; c < 3; ++c) v[k++] = cloud.normals(i, c);
  if (cloud.has_colors()) {
    const float rgb[3] = {cloud.colors(i, 0), cloud.colors(i, 1), cloud.colors(i, 2)};
    const std::uint32_t packed = pack_rgb(rgb);
    std::memcpy(&v[k++], &packed, 4);
  }
  return k;
}

std::string ascii_body(const PointCloud& cloud) {
  std::string s;
  s.reserve(cloud.size() * 40);
  float v[7];
  for (Eigen::Index i = 0; i < cloud.positions.rows(); ++i) {
    const int k = point_values(cloud, i, v);
    const int nfloat = cloud.has_colors() ? k - 1 : k;
    for (int j = 0; j < nfloat; ++j) {
      if (j) s += ' ';
      append_float(s, v[j]);
    }
    if (cloud.has_colors()) {
      std::uint32_t packed;
      std::memcpy(&packed, &v[k - 1], 4);
      s += ' ';
      s += std::to_string(packed);
    }
    s += '\n';
  }
  return s;
}

std::string binary_records(const PointCloud& cloud, bool column_major) {
  float v[7];
  const int nf = point_values(cloud, 0, v);  // only for the field count; cloud is non-empty here
  const std::size_t n = cloud.size();
  std::string s(n * nf * 4, '\0');
  float* out = reinterpret_cast<float*>(s.data());
  for (std::size_t i = 0; i < n; ++i) {
    point_values(cloud, static_cast<Eigen::Index>(i), v);
    for (int f = 0; f < nf; ++f) {
      const std::size_t at = column_major ? f * n + i : i * nf + f;
      std::memcpy(out + at, &v[f], 4);
    }
  }
  return s;
}

std::string compressed_body(const std::string& path, const PointCloud& cloud) {
  const std::string raw = cloud.empty() ? std::string() : binary_records(cloud, true);
  INFERMOD_CHECK(raw.size() <= std::numeric_limits<std::uint32_t>::max() / 2,
                 path << ": " << cloud.size() << " points are too many for PCD binary_compressed (4 GiB limit)");
  std::string packed(raw.size() + raw.size() / 16 + 64, '\0');
  unsigned compressed = 0;
  if (!raw.empty()) {
    compressed = lzf_compress(raw.data(), static_cast<unsigned>(raw.size()), packed.data(), static_cast<unsigned>(packed.size()));
    INFERMOD_CHECK(compressed > 0, path << ": LZF compression failed");
  }
  std::string s(8, '\0');
  const std::uint32_t sizes[2] = {compressed, static_cast<std::uint32_t>(raw.size())};
  std::memcpy(s.data(), sizes, 8);
  s.append(packed.data(), compressed);
  return s;
}

std::string pcd_bytes(const std::string& path, const PointCloud& cloud, PcdEncoding encoding, std::size_t width, std::size_t height,
                      const Eigen::Vector4f& orientation) {
  switch (encoding) {
    case PcdEncoding::Ascii: return pcd_header(cloud, "ascii", width, height, orientation) + ascii_body(cloud);
    case PcdEncoding::Binary:
      return pcd_header(cloud, "binary", width, height, orientation) + (cloud.empty() ? std::string() : binary_records(cloud, false));
    case PcdEncoding::BinaryCompressed:
      return pcd_header(cloud, "binary_compressed", width, height, orientation) + compressed_body(path, cloud);
  }
  return {};
}

}  // namespace

CloudFile read_pcd(const std::string& path) {
  const std::string bytes = detail::read_file_bytes(path);
  const PcdHeader h = parse_header(path, bytes);
  CloudFile out;
  out.info.format = "pcd " + h.data;
  for (const auto& f : h.fields) out.info.fields.push_back(f.name);
  if (h.height > 1) out.info.width = h.width, out.info.height = h.height;
  out.cloud.viewpoint = h.viewpoint;
  if (h.viewpoint) out.info.viewpoint_orientation = h.orientation;
  if (h.data == "ascii") read_ascii(path, bytes, h, out);
  else if (h.data == "binary") read_binary(path, bytes, h, out);
  else read_binary_compressed(path, bytes, h, out);
  return out;
}

void write_pcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  validate_point_cloud(cloud, path.c_str());
  detail::write_file_bytes(path, pcd_bytes(path, cloud, encoding, cloud.size(), 1, Eigen::Vector4f(1, 0, 0, 0)));
}

void write_organized_pcd(const std::string& path, const Points& grid, int width, int height, const Eigen::Vector3f& origin,
                         const Eigen::Quaternionf& orientation, PcdEncoding encoding) {
  INFERMOD_CHECK(width >= 1 && height >= 1 && grid.rows() == static_cast<Eigen::Index>(width) * height,
                 path << ": an organized " << width << "x" << height << " cloud needs " << static_cast<long long>(width) * height
                      << " rows, got " << grid.rows());
  INFERMOD_CHECK(origin.allFinite() && orientation.coeffs().allFinite(), path << ": the viewpoint is not finite");
  for (Eigen::Index i = 0; i < grid.rows(); ++i)
    INFERMOD_CHECK(grid.row(i).allFinite() || grid.row(i).array().isNaN().all(),
                   path << ": pixel " << i << " is neither a finite point nor all NaN (no return)");
  PointCloud cloud;
  cloud.positions = grid;
  cloud.viewpoint = origin;
  const Eigen::Quaternionf q = orientation.normalized();
  detail::write_file_bytes(path, pcd_bytes(path, cloud, encoding, static_cast<std::size_t>(width), static_cast<std::size_t>(height),
                                           Eigen::Vector4f(q.w(), q.x(), q.y(), q.z())));
}

}  // namespace infermod
