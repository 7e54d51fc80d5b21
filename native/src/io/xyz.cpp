#include "infermod/io/xyz.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"
#include "io/detail/file_bytes.h"

namespace infermod {
namespace {

// A normal written by any tool is unit length to a few digits; colors almost never are.
constexpr double kUnitTolerance = 1e-2;

bool is_separator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == ',' || c == ';'; }

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_separator(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

bool parse_float(std::string_view w, float& v) {
  const char* b = w.data();
  const char* end = b + w.size();
  if (b < end && *b == '+') ++b;
  auto r = std::from_chars(b, end, v);
  if (r.ec == std::errc::result_out_of_range) {  // denormal or beyond float: parse wide, then narrow
    double d = 0;
    r = std::from_chars(b, end, d);
    // Beyond even double from_chars leaves d untouched (0); strtod gives inf there, which the
    // finite check then reports, instead of a silent 0 (1e400). An underflow becomes 0, as it should.
    if (r.ec == std::errc::result_out_of_range) d = std::strtod(std::string(b, end).c_str(), nullptr);
    v = static_cast<float>(d);
  }
  return r.ptr == end && b < end && (r.ec == std::errc() || r.ec == std::errc::result_out_of_range);
}

bool is_number(std::string_view w) {
  float v;
  return parse_float(w, v);
}

bool is_comment(std::string_view first_token) {
  return first_token[0] == '#' || (first_token.size() >= 2 && first_token[0] == '/' && first_token[1] == '/');
}

// The numbers of the file as one row-major table.
struct Table {
  std::vector<float> values;
  std::vector<std::size_t> lines;  // file line of each row, for messages about a row's values
  std::size_t columns = 0;
  std::size_t rows() const { return columns ? values.size() / columns : 0; }
  float at(std::size_t r, std::size_t c) const { return values[r * columns + c]; }
};

struct Preamble {
  std::optional<std::size_t> count;  // PTS point count line
  std::size_t count_line = 0;
  std::vector<std::string> header;   // column names from a header line of words
  std::size_t header_line = 0;
};

Table read_table(const std::string& path, const std::string& bytes, Preamble& pre) {
  Table t;
  std::size_t first_data_line = 0, pos = 0, line_no = 0;
  bool preamble_open = true;  // a count or header line may only precede the data
  t.values.reserve(bytes.size() / 8);
  while (pos < bytes.size()) {
    const std::size_t eol = std::min(bytes.find('\n', pos), bytes.size());
    const std::string_view line(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const auto tokens = split_tokens(line);
    if (tokens.empty() || is_comment(tokens[0])) continue;
    if (preamble_open) {
      std::size_t count = 0;
      const auto& w = tokens[0];
      const auto r = std::from_chars(w.data(), w.data() + w.size(), count);
      if (tokens.size() == 1 && r.ec == std::errc() && r.ptr == w.data() + w.size() && !pre.count) {
        pre.count = count, pre.count_line = line_no;
        continue;
      }
      if (std::none_of(tokens.begin(), tokens.end(), is_number) && pre.header.empty()) {
        for (const auto& tok : tokens) {
          // Column names reach Python as str: bytes that are not UTF-8 would not decode there.
          INFERMOD_CHECK(is_valid_utf8(tok) && printable(tok, 0) == tok,
                         path << ": line " << line_no << ": expected numbers or column names, found '" << printable(tok) << "'");
          pre.header.emplace_back(tok);
        }
        pre.header_line = line_no;
        continue;
      }
      preamble_open = false;
    }
    if (t.columns == 0) {
      t.columns = tokens.size();
      first_data_line = line_no;
      INFERMOD_CHECK(t.columns == 3 || t.columns == 4 || t.columns == 6 || t.columns == 7 || t.columns == 9,
                     path << ": line " << line_no << ": expected 3, 4, 6, 7 or 9 numbers (x y z and optional "
                          << "intensity, color, normal), found " << t.columns);
    }
    INFERMOD_CHECK(tokens.size() == t.columns, path << ": line " << line_no << ": expected " << t.columns
                                                    << " numbers like line " << first_data_line << ", found " << tokens.size());
    for (std::size_t c = 0; c < tokens.size(); ++c) {
      float v = 0;
      INFERMOD_CHECK(parse_float(tokens[c], v),
                     path << ": line " << line_no << ": expected a number in column " << c + 1 << ", found '" << printable(tokens[c]) << "'");
      INFERMOD_CHECK(std::isfinite(v), path << ": line " << line_no << ": column " << c + 1 << " is " << printable(tokens[c])
                                            << "; expected a finite number within the range of a 32-bit float");
      t.values.push_back(v);
    }
    t.lines.push_back(line_no);
  }
  if (pre.count)
    INFERMOD_CHECK(*pre.count == t.rows(), path << ": line " << pre.count_line << " announces " << *pre.count
                                                << " points but the file holds " << t.rows());
  if (!pre.header.empty() && t.columns != 0)
    INFERMOD_CHECK(pre.header.size() == t.columns, path << ": line " << pre.header_line << ": header names "
                                                        << pre.header.size() << " columns but line " << first_data_line
                                                        << " has " << t.columns << " numbers");
  return t;
}

bool unit_on_every_row(const Table& t, std::size_t first) {
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const double a = t.at(r, first), b = t.at(r, first + 1), c = t.at(r, first + 2);
    if (std::abs(std::sqrt(a * a + b * b + c * c) - 1.0) > kUnitTolerance) return false;
  }
  return true;
}

bool color_range_on_every_row(const Table& t, std::size_t first) {
  for (std::size_t r = 0; r < t.rows(); ++r)
    for (std::size_t c = first; c < first + 3; ++c)
      if (t.at(r, c) < 0.0f || t.at(r, c) > 255.0f) return false;
  return true;
}

// Which columns hold the normal and the color (npos when absent), decided from the values.
struct Columns {
  static constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::size_t normal = none;
  std::size_t color = none;
  std::vector<std::string> names;
};

Columns classify(const std::string& path, const Table& t) {
  Columns c;
  switch (t.columns) {
    case 3: c.names = {"x", "y", "z"}; break;
    case 4: c.names = {"x", "y", "z", "intensity"}; break;
    case 6:
      // Normals only when every row's triple is unit length; a color file where every color
      // happens to be unit length (e.g. all (1, 0, 0)) is indistinguishable and read as normals.
      if (unit_on_every_row(t, 3)) c.normal = 3, c.names = {"x", "y", "z", "nx", "ny", "nz"};
      else c.color = 3, c.names = {"x", "y", "z", "r", "g", "b"};
      break;
    case 7:
      // The Leica PTS layout (intensity before color) wins whenever its color columns fit 0..255.
      if (color_range_on_every_row(t, 4)) c.color = 4, c.names = {"x", "y", "z", "intensity", "r", "g", "b"};
      else c.color = 3, c.names = {"x", "y", "z", "r", "g", "b", "intensity"};
      break;
    case 9: {
      // Our own writer's order (normal first) wins when both triples are unit length.
      const bool first_unit = unit_on_every_row(t, 3), second_unit = unit_on_every_row(t, 6);
      INFERMOD_CHECK(first_unit || second_unit, path << ": 9 columns but neither columns 4-6 nor 7-9 are a unit normal "
                                                     << "on every line (expected x y z r g b nx ny nz or x y z nx ny nz r g b)");
      if (first_unit) c.normal = 3, c.color = 6, c.names = {"x", "y", "z", "nx", "ny", "nz", "r", "g", "b"};
      else c.color = 3, c.normal = 6, c.names = {"x", "y", "z", "r", "g", "b", "nx", "ny", "nz"};
      break;
    }
    default: break;
  }
  return c;
}

PointCloud make_cloud(const std::string& path, const Table& t, const Columns& c) {
  PointCloud cloud;
  const std::size_t n = t.rows();
  const auto rows = static_cast<Eigen::Index>(n);
  cloud.positions.resize(rows, 3);
  for (std::size_t r = 0; r < n; ++r)
    for (int k = 0; k < 3; ++k) cloud.positions(static_cast<Eigen::Index>(r), k) = t.at(r, static_cast<std::size_t>(k));
  if (c.normal != Columns::none) {
    cloud.normals.resize(rows, 3);
    for (std::size_t r = 0; r < n; ++r) {
      Eigen::Vector3f v(t.at(r, c.normal), t.at(r, c.normal + 1), t.at(r, c.normal + 2));
      cloud.normals.row(static_cast<Eigen::Index>(r)) = v.normalized().transpose();
    }
  }
  if (c.color != Columns::none) {
    float max_value = 0.0f;
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t k = 0; k < 3; ++k) {
        const float v = t.at(r, c.color + k);
        INFERMOD_CHECK(v >= 0.0f && v <= 255.0f, path << ": line " << t.lines[r] << ": color value " << v
                                                      << " in column " << c.color + k + 1 << " is outside 0..255");
        max_value = std::max(max_value, v);
      }
    const float divisor = max_value > 1.0f ? 255.0f : 1.0f;
    cloud.colors.resize(rows, 3);
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t k = 0; k < 3; ++k)
        cloud.colors(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = t.at(r, c.color + k) / divisor;
  }
  return cloud;
}

void append_float(std::string& s, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest text that reads back exactly
  s.append(buf, r.ptr);
}

}  // namespace

CloudFile read_xyz(const std::string& path) {
  const std::string bytes = detail::read_file_bytes(path);
  Preamble pre;
  const Table table = read_table(path, bytes, pre);
  Columns columns = classify(path, table);
  CloudFile out;
  out.cloud = make_cloud(path, table, columns);
  out.info.format = "xyz";
  out.info.fields = pre.header.empty() ? columns.names : pre.header;
  return out;
}

void write_xyz(const std::string& path, const PointCloud& cloud) {
  validate_point_cloud(cloud, path.c_str());
  std::string s;
  s.reserve(cloud.size() * 48);
  for (Eigen::Index i = 0; i < cloud.positions.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) s += ' ';
      append_float(s, cloud.positions(i, k));
    }
    if (cloud.has_normals())
      for (int k = 0; k < 3; ++k) s += ' ', append_float(s, cloud.normals(i, k));
    if (cloud.has_colors())
      for (int k = 0; k < 3; ++k) {
        const float v = std::min(1.0f, std::max(0.0f, cloud.colors(i, k)));
        s += ' ';
        s += std::to_string(std::lround(v * 255.0f));
      }
    s += '\n';
  }
  detail::write_file_bytes(path, s);
}

}  // namespace infermod
