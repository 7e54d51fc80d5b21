#include "infermod/io/obj.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"
#include "io/detail/file_bytes.h"
#include "io/detail/text_scan.h"

namespace infermod {
namespace {

/// One face corner: 0-based vertex index and normal index (-1 when the corner names none).
struct Corner {
  std::int32_t vertex = 0;
  std::int32_t normal = -1;
};

std::string plural(const char* what) { return std::string(what) == "vertex" ? "vertices" : std::string(what) + "s"; }

class ObjParser {
 public:
  ObjParser(const std::string& bytes, const std::string& path)
      : lines_(bytes.data(), bytes.data() + bytes.size()), path_(path) {}

  Mesh parse() {
    const char* begin;
    const char* end;
    while (lines_.next(begin, end)) {
      // A '#' starts a comment anywhere on a line.
      if (const void* hash = std::memchr(begin, '#', static_cast<std::size_t>(end - begin))) end = static_cast<const char*>(hash);
      const char* p = begin;
      const auto keyword = detail::next_token(p, end);
      if (keyword == "v") {
        read_vertex(p, end);
      } else if (keyword == "vn") {
        read_normal(p, end);
      } else if (keyword == "f") {
        read_face(p, end);
      }
      // Everything else (vt, vp, g, o, s, usemtl, mtllib, l, p, ...) carries nothing a mesh needs.
    }
    INFERMOD_CHECK(!triangles_.empty(), path_ << ": contains no faces (\"f\" lines); a mesh is needed");
    return build_mesh();
  }

 private:
  std::string where() const { return path_ + ": line " + std::to_string(lines_.line()) + ": "; }

  [[noreturn]] void expected(const char* p, const char* end, const char* what) const {
    const auto token = detail::next_token(p, end);
    INFERMOD_CHECK(false, where() << "expected " << what << ", found "
                                  << (token.empty() ? std::string("the end of the line") : "\"" + printable(token) + "\""));
    std::abort();  // unreachable: the check above always throws
  }

  void read_triple(const char*& p, const char* end, float* out, const char* what) const {
    for (int c = 0; c < 3; ++c)
      if (!detail::parse_field(p, end, out[c])) expected(p, end, what);
  }

  void read_vertex(const char* p, const char* end) {
    float xyz[3];
    read_triple(p, end, xyz, "three numbers x y z after \"v\"");
    // Optional w, or the r g b of the vertex-color extension: checked but unused.
    for (float extra; !detail::is_blank_line(p, end);)
      if (!detail::parse_field(p, end, extra)) expected(p, end, "a number or the end of the line");
    INFERMOD_CHECK(std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]),
                   where() << "vertex " << vertices_.size() / 3 << " has a NaN or infinite coordinate");
    vertices_.insert(vertices_.end(), xyz, xyz + 3);
  }

  void read_normal(const char* p, const char* end) {
    float n[3];
    read_triple(p, end, n, "three numbers after \"vn\"");
    if (!detail::is_blank_line(p, end)) expected(p, end, "the end of the line after three numbers");
    INFERMOD_CHECK(std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]),
                   where() << "normal " << normals_.size() / 3 << " has a NaN or infinite component");
    normals_.insert(normals_.end(), n, n + 3);
  }

  /// A 1-based (or negative, end-relative) index into count items defined so far, made 0-based.
  std::int32_t resolve(long long index, std::size_t count, const char* what) const {
    INFERMOD_CHECK(index != 0, where() << what << " index 0 is invalid; OBJ indices start at 1");
    const long long resolved = index > 0 ? index - 1 : static_cast<long long>(count) + index;
    INFERMOD_CHECK(resolved >= 0 && resolved < static_cast<long long>(count),
                   where() << "face names " << what << " " << index << ", but only " << count << " "
                           << (count == 1 ? std::string(what) + " is" : plural(what) + " are")
                           << " defined before this line");
    return static_cast<std::int32_t>(resolved);
  }

  /// Parses "v", "v/vt", "v//vn" or "v/vt/vn" at p (after blanks).
  Corner read_corner(const char*& p, const char* end) const {
    const char* start = p;
    constexpr const char* kForm = "a face corner like 3, 3/1, 3//2 or 3/1/2";
    long long v = 0;
    auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc()) expected(start, end, kForm);
    p = r.ptr;
    Corner corner;
    corner.vertex = resolve(v, vertices_.size() / 3, "vertex");
    if (p < end && *p == '/') {
      ++p;
      if (p < end && *p != '/') {
        long long texture;  // texture coordinates are not kept
        r = std::from_chars(p, end, texture);
        if (r.ec != std::errc()) expected(start, end, kForm);
        p = r.ptr;
      }
      if (p < end && *p == '/') {
        ++p;
        long long n = 0;
        r = std::from_chars(p, end, n);
        if (r.ec != std::errc()) expected(start, end, kForm);
        p = r.ptr;
        corner.normal = resolve(n, normals_.size() / 3, "normal");
      }
    }
    if (p < end && !detail::is_blank(*p)) expected(start, end, kForm);
    return corner;
  }

  void read_face(const char* p, const char* end) {
    corners_.clear();
    for (p = detail::skip_blanks(p, end); p < end; p = detail::skip_blanks(p, end)) corners_.push_back(read_corner(p, end));
    INFERMOD_CHECK(corners_.size() >= 3, where() << "a face has " << corners_.size()
                                                 << " corners; at least 3 are needed");
    for (std::size_t c = 2; c < corners_.size(); ++c)
      triangles_.insert(triangles_.end(), {corners_[0].vertex, corners_[c - 1].vertex, corners_[c].vertex});
    for (const auto& corner : corners_) {
      if (corner.normal < 0) every_corner_has_normal_ = false;
      if (every_corner_has_normal_) corner_normals_.push_back(corner);
    }
    if (!every_corner_has_normal_) corner_normals_.clear();
  }

  Mesh build_mesh() const {
    Mesh mesh;
    mesh.vertices = Eigen::Map<const Points>(vertices_.data(), static_cast<Eigen::Index>(vertices_.size() / 3), 3);
    mesh.faces = Eigen::Map<const Faces>(triangles_.data(), static_cast<Eigen::Index>(triangles_.size() / 3), 3);
    if (every_corner_has_normal_) mesh.vertex_normals = summed_normals(mesh.vertices.rows());
    return mesh;
  }

  /// Per vertex, the normalized sum of the (unit-length) normals its corners name; (0, 0, 0) for
  /// a vertex no face uses or whose corner normals cancel. vn records need not be unit length,
  /// so each is normalized first: a long one must not outweigh the others.
  Points summed_normals(Eigen::Index vertex_count) const {
    Points sums = Points::Zero(vertex_count, 3);
    Points normals = Eigen::Map<const Points>(normals_.data(), static_cast<Eigen::Index>(normals_.size() / 3), 3);
    for (Eigen::Index i = 0; i < normals.rows(); ++i) {
      const float length = normals.row(i).norm();
      if (length > 0.0f) normals.row(i) /= length;
    }
    for (const auto& corner : corner_normals_) sums.row(corner.vertex) += normals.row(corner.normal);
    for (Eigen::Index i = 0; i < vertex_count; ++i) {
      const float length = sums.row(i).norm();
      if (length > 0.0f) sums.row(i) /= length;
    }
    return sums;
  }

  detail::LineCursor lines_;
  const std::string& path_;
  std::vector<float> vertices_;  // 3 per vertex
  std::vector<float> normals_;   // 3 per normal
  std::vector<std::int32_t> triangles_;
  std::vector<Corner> corners_;  // of the face being read
  std::vector<Corner> corner_normals_;
  bool every_corner_has_normal_ = true;
};

void append_number(std::string& out, float value) {
  char buffer[32];
  out.push_back(' ');
  out.append(buffer, std::to_chars(buffer, buffer + sizeof(buffer), value).ptr);
}

void append_index(std::string& out, std::int32_t zero_based, bool with_normal) {
  char buffer[16];
  char* end = std::to_chars(buffer, buffer + sizeof(buffer), zero_based + 1).ptr;
  out.push_back(' ');
  out.append(buffer, end);
  if (with_normal) {
    out += "//";
    out.append(buffer, end);
  }
}

}  // namespace

Mesh read_obj(const std::string& path) {
  const std::string bytes = detail::read_file_bytes(path);
  return ObjParser(bytes, path).parse();
}

void write_obj(const std::string& path, const Mesh& mesh) {
  validate_mesh(mesh, path.c_str());
  const bool normals = mesh.vertex_normals.rows() > 0;
  std::string out = "# written by infermod\n";
  out.reserve(out.size() + mesh.vertex_count() * (normals ? 80 : 40) + mesh.face_count() * 40);
  for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i) {
    out += 'v';
    for (int c = 0; c < 3; ++c) append_number(out, mesh.vertices(i, c));
    out += '\n';
  }
  for (Eigen::Index i = 0; normals && i < mesh.vertex_normals.rows(); ++i) {
    out += "vn";
    for (int c = 0; c < 3; ++c) append_number(out, mesh.vertex_normals(i, c));
    out += '\n';
  }
  // Vertex i's normal is normal i, so each corner names both with the same index.
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    out += 'f';
    for (int c = 0; c < 3; ++c) append_index(out, mesh.faces(f, c), normals);
    out += '\n';
  }
  detail::write_file_bytes(path, out);
}

}  // namespace infermod
