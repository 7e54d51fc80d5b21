#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/geometry/bounds.h"
#include "infermod/io/ply.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Builds binary payloads by hand, byte order chosen per builder (independent of write_ply).
struct Bytes {
  bool big = false;
  std::string data;
  template <typename T>
  Bytes& put(T value) {
    char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    data.append(b, sizeof(T));
    return *this;
  }
};

/// Runs f, which must throw infermod::Error whose message holds every one of parts.
template <typename F>
void expect_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no infermod::Error thrown";
  } catch (const Error& e) {
    const std::string message = e.what();
    for (const auto& part : parts) EXPECT_NE(message.find(part), std::string::npos) << "\"" << part << "\" not in: " << message;
  }
}

/// Writes text to a fresh file and expects read_ply to fail naming the file and parts.
void expect_ply_error(const std::string& name, const std::string& text, std::vector<std::string> parts) {
  const std::string path = test::temp_path(name);
  write_bytes(path, text);
  parts.push_back(path);
  expect_error([&] { read_ply(path); }, parts);
}

const char* kAsciiHead = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

PointCloud colored_sphere(int n) {
  PointCloud cloud = test::sphere_cloud(n, 2.0f, Eigen::Vector3f(1, -2, 3));
  cloud.colors.resize(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) cloud.colors(i, c) = static_cast<float>((i * 7 + c * 31) % 256) / 255.0f;
  return cloud;
}

Faces strip_faces(int n) {
  Faces faces(n - 2, 3);
  for (int i = 0; i + 2 < n; ++i) faces.row(i) << i, i + 1, i + 2;
  return faces;
}

/// The vertex count a PLY header declares, read from the text without the reader under test.
long long header_vertex_count(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(600, '\0');
  in.read(head.data(), 600);
  const auto at = head.find("element vertex ");
  return at == std::string::npos ? -1 : std::stoll(head.substr(at + 15));
}

}  // namespace

TEST(Ply, RoundTripsAllEncodingsWithNormalsColorsAndFaces) {
  const int n = 200;
  const PointCloud cloud = colored_sphere(n);
  const Faces faces = strip_faces(n);
  const std::pair<PlyEncoding, const char*> encodings[] = {{PlyEncoding::Ascii, "ply ascii"},
                                                           {PlyEncoding::BinaryLittleEndian, "ply binary_little_endian"},
                                                           {PlyEncoding::BinaryBigEndian, "ply binary_big_endian"}};
  for (const auto& [encoding, format] : encodings) {
    SCOPED_TRACE(format);
    const std::string path = test::temp_path("round_trip.ply");
    write_ply(path, cloud, faces, encoding);
    const CloudFile file = read_ply(path);
    EXPECT_EQ(file.info.format, format);
    EXPECT_EQ(file.info.fields, (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"}));
    ASSERT_EQ(file.cloud.size(), static_cast<std::size_t>(n));
    EXPECT_TRUE(file.cloud.positions == cloud.positions);  // float32 text and binary are exact
    EXPECT_TRUE(file.cloud.normals == cloud.normals);
    ASSERT_TRUE(file.cloud.has_colors());
    EXPECT_LT((file.cloud.colors - cloud.colors).cwiseAbs().maxCoeff(), 1e-6f);
    EXPECT_TRUE(file.faces == faces);
  }
}

TEST(Ply, WrittenBinaryHasTheDocumentedLayout) {
  PointCloud cloud = colored_sphere(10);
  const Faces faces = strip_faces(10);
  const std::string path = test::temp_path("layout.ply");
  write_ply(path, cloud, faces, PlyEncoding::BinaryLittleEndian);
  const std::string bytes = read_bytes(path);
  const auto end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  for (const char* line : {"format binary_little_endian 1.0", "element vertex 10", "property float x", "property float nz",
                           "property uchar red", "property uchar blue", "element face 8",
                           "property list uchar int vertex_indices"})
    EXPECT_NE(header.find(line), std::string::npos) << line;
  const std::size_t body = bytes.size() - (end + 11);
  EXPECT_EQ(body, 10u * (12 + 12 + 3) + 8u * (1 + 12));
  // First vertex: three little-endian floats at the start of the body.
  float x;
  std::memcpy(&x, bytes.data() + end + 11, 4);
  EXPECT_EQ(x, cloud.positions(0, 0));
}

TEST(Ply, WriterRoundsAndClampsColors) {
  PointCloud cloud;
  cloud.positions = Points::Zero(1, 3);
  cloud.colors.resize(1, 3);
  cloud.colors << 1.2f, -0.1f, 0.5f;
  const std::string path = test::temp_path("clamp.ply");
  write_ply(path, cloud, Faces(), PlyEncoding::Ascii);
  const std::string text = read_bytes(path);
  EXPECT_NE(text.find("\n0 0 0 255 0 128\n"), std::string::npos) << text;
  const CloudFile file = read_ply(path);
  EXPECT_FLOAT_EQ(file.cloud.colors(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(file.cloud.colors(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(file.cloud.colors(0, 2), 128.0f / 255.0f);
}

TEST(Ply, WriterValidatesTheCloudAndFaces) {
  PointCloud cloud;
  cloud.positions = Points::Zero(3, 3);
  const std::string path = test::temp_path("bad.ply");
  Faces faces(1, 3);
  faces << 0, 1, 3;
  expect_error([&] { write_ply(path, cloud, faces); }, {path, "face 0", "vertex 3"});
  cloud.positions(1, 2) = std::numeric_limits<float>::infinity();
  expect_error([&] { write_ply(path, cloud); }, {path, "point 1"});
  cloud.positions(1, 2) = 0;
  cloud.normals = Points::Zero(2, 3);
  expect_error([&] { write_ply(path, cloud); }, {path, "2 normals for 3 points"});
}

TEST(Ply, AsciiQuadAndPentagonAreFanTriangulated) {
  const std::string path = test::temp_path("polygons.ply");
  write_bytes(path,
              "ply\nformat ascii 1.0\ncomment a quad and a pentagon\nobj_info hand written\n"
              "element vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
              "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n3 1 0\n2 2 0\n"
              "4 0 1 2 3\n5 3 4 5 6 0\n");
  const CloudFile file = read_ply(path);
  EXPECT_EQ(file.info.format, "ply ascii");
  ASSERT_EQ(file.cloud.size(), 7u);
  EXPECT_EQ(file.cloud.positions(5, 0), 3.0f);
  EXPECT_FALSE(file.cloud.has_normals());
  EXPECT_FALSE(file.cloud.has_colors());
  Faces expected(5, 3);
  expected << 0, 1, 2, 0, 2, 3, 3, 4, 5, 3, 5, 6, 3, 6, 0;
  ASSERT_EQ(file.faces.rows(), 5);
  EXPECT_TRUE(file.faces == expected) << file.faces;
}

TEST(Ply, AsciiToleratesCrLfBlankLinesTabsAndPlusSigns) {
  const std::string path = test::temp_path("crlf.ply");
  write_bytes(path,
              "ply\r\nformat ascii 1.0\r\ncomment made on Windows\r\nelement vertex 2\r\nproperty double x\r\n"
              "property double y\r\nproperty double z\r\nproperty uchar diffuse_red\r\nproperty uchar diffuse_green\r\n"
              "property uchar diffuse_blue\r\nend_header\r\n"
              "1.5\t-2 +3e2 255 0 51\r\n\r\n  -0.25 0 1e-3 0 255 102  \r\n");
  const CloudFile file = read_ply(path);
  ASSERT_EQ(file.cloud.size(), 2u);
  EXPECT_EQ(file.cloud.positions.row(0), Eigen::RowVector3f(1.5f, -2.0f, 300.0f));
  EXPECT_EQ(file.cloud.positions.row(1), Eigen::RowVector3f(-0.25f, 0.0f, 1e-3f));
  ASSERT_TRUE(file.cloud.has_colors());
  EXPECT_FLOAT_EQ(file.cloud.colors(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(file.cloud.colors(0, 2), 0.2f);
  EXPECT_FLOAT_EQ(file.cloud.colors(1, 1), 1.0f);
  EXPECT_FLOAT_EQ(file.cloud.colors(1, 2), 0.4f);
}

TEST(Ply, BigEndianDoublesAndMixedTypesWrittenByHand) {
  Bytes body{true};
  // vertex: double x, double y, double z, short quality, float nx ny nz, uchar red green blue
  const double xyz[2][3] = {{0.1, -2.5, 1e10}, {123456.789, 0.0, -1.0 / 3.0}};
  for (int i = 0; i < 2; ++i) {
    body.put(xyz[i][0]).put(xyz[i][1]).put(xyz[i][2]).put<std::int16_t>(-7);
    body.put(0.0f).put(i == 0 ? 1.0f : -1.0f).put(0.0f);
    body.put<std::uint8_t>(255).put<std::uint8_t>(0).put<std::uint8_t>(static_cast<std::uint8_t>(i * 51));
  }
  // face: list ushort uint; a triangle
  body.put<std::uint16_t>(3).put<std::uint32_t>(1).put<std::uint32_t>(0).put<std::uint32_t>(1);
  const std::string header =
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float64 x\nproperty float64 y\n"
      "property float64 z\nproperty int16 quality\nproperty float32 nx\nproperty float32 ny\nproperty float32 nz\n"
      "property uint8 red\nproperty uint8 green\nproperty uint8 blue\n"
      "element face 1\nproperty list ushort uint vertex_indices\nend_header\n";
  const std::string path = test::temp_path("big.ply");
  write_bytes(path, header + body.data);
  const CloudFile file = read_ply(path);
  EXPECT_EQ(file.info.format, "ply binary_big_endian");
  EXPECT_EQ(file.info.fields, (std::vector<std::string>{"x", "y", "z", "quality", "nx", "ny", "nz", "red", "green", "blue"}));
  ASSERT_EQ(file.cloud.size(), 2u);
  for (int i = 0; i < 2; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(file.cloud.positions(i, c), static_cast<float>(xyz[i][c]));
  EXPECT_EQ(file.cloud.normals.row(1), Eigen::RowVector3f(0, -1, 0));
  EXPECT_FLOAT_EQ(file.cloud.colors(1, 2), 51.0f / 255.0f);
  ASSERT_EQ(file.faces.rows(), 1);
  EXPECT_EQ(file.faces.row(0), (Eigen::Matrix<std::int32_t, 1, 3>(1, 0, 1)));
}

TEST(Ply, LittleEndianIntegerCoordinatesFloatColorsAndVertexListsWrittenByHand) {
  Bytes body{false};
  // vertex: short x, uchar y, int z, list uchar float tags, float r g b as red green blue
  body.put<std::int16_t>(-300).put<std::uint8_t>(200).put<std::int32_t>(70000);
  body.put<std::uint8_t>(2).put(9.0f).put(8.0f);
  body.put(0.25f).put(2.0f).put(-1.0f);  // out-of-range float colors are clamped
  body.put<std::int16_t>(1).put<std::uint8_t>(2).put<std::int32_t>(3);
  body.put<std::uint8_t>(0);
  body.put(0.5f).put(0.5f).put(0.5f);
  body.put<std::int16_t>(4).put<std::uint8_t>(5).put<std::int32_t>(6);
  body.put<std::uint8_t>(1).put(1.0f);
  body.put(1.0f).put(0.0f).put(0.0f);
  // face: list int int8 vertex_index (the other common name), a quad
  body.put<std::int32_t>(4).put<std::int8_t>(2).put<std::int8_t>(1).put<std::int8_t>(0).put<std::int8_t>(1);
  body.data += "trailing padding is tolerated";
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty short x\nproperty uchar y\nproperty int z\n"
      "property list uchar float tags\nproperty float red\nproperty float green\nproperty float blue\n"
      "element face 1\nproperty list int int8 vertex_index\nend_header\n";
  const std::string path = test::temp_path("mixed.ply");
  write_bytes(path, header + body.data);
  const CloudFile file = read_ply(path);
  ASSERT_EQ(file.cloud.size(), 3u);
  EXPECT_EQ(file.cloud.positions.row(0), Eigen::RowVector3f(-300, 200, 70000));
  EXPECT_EQ(file.cloud.positions.row(2), Eigen::RowVector3f(4, 5, 6));
  EXPECT_EQ(file.cloud.colors.row(0), Eigen::RowVector3f(0.25f, 1.0f, 0.0f));
  EXPECT_EQ(file.cloud.colors.row(1), Eigen::RowVector3f(0.5f, 0.5f, 0.5f));
  Faces expected(2, 3);
  expected << 2, 1, 0, 2, 0, 1;
  EXPECT_TRUE(file.faces == expected) << file.faces;
}

TEST(Ply, UnknownPropertiesAndElementsAreSkipped) {
  const char* header =
      "ply\nformat %s 1.0\n"
      "element material 2\nproperty uchar ambient\nproperty list uchar uchar name\n"
      "element vertex 2\nproperty float confidence\nproperty float x\nproperty list uchar int tags\nproperty float y\n"
      "property float z\nproperty uchar alpha\n"
      "element face 1\nproperty uchar flags\nproperty list uchar int vertex_indices\nproperty float quality\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  const std::vector<std::string> fields = {"confidence", "x", "tags", "y", "z", "alpha"};
  // ascii
  {
    char head[1024];
    std::snprintf(head, sizeof(head), header, "ascii");
    const std::string path = test::temp_path("unknown.ply");
    write_bytes(path, std::string(head) + "7 3 1 2 3\n8 0\n0.5 1 2 10 20 2 3 9\n0.5 4 0 5 6 9\n1 3 0 1 0 0.5\n0 1\n");
    const CloudFile file = read_ply(path);
    EXPECT_EQ(file.info.fields, fields);
    ASSERT_EQ(file.cloud.size(), 2u);
    EXPECT_EQ(file.cloud.positions.row(0), Eigen::RowVector3f(1, 2, 3));
    EXPECT_EQ(file.cloud.positions.row(1), Eigen::RowVector3f(4, 5, 6));
    EXPECT_FALSE(file.cloud.has_colors());  // alpha alone is no color
    ASSERT_EQ(file.faces.rows(), 1);
    EXPECT_EQ(file.faces.row(0), (Eigen::Matrix<std::int32_t, 1, 3>(0, 1, 0)));
  }
  // binary, same content
  {
    char head[1024];
    std::snprintf(head, sizeof(head), header, "binary_little_endian");
    Bytes b;
    b.put<std::uint8_t>(7).put<std::uint8_t>(3).put<std::uint8_t>(1).put<std::uint8_t>(2).put<std::uint8_t>(3);
    b.put<std::uint8_t>(8).put<std::uint8_t>(0);
    b.put(0.5f).put(1.0f).put<std::uint8_t>(2).put<std::int32_t>(10).put<std::int32_t>(20).put(2.0f).put(3.0f).put<std::uint8_t>(9);
    b.put(0.5f).put(4.0f).put<std::uint8_t>(0).put(5.0f).put(6.0f).put<std::uint8_t>(9);
    b.put<std::uint8_t>(1).put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(0).put(0.5f);
    b.put<std::int32_t>(0).put<std::int32_t>(1);
    const std::string path = test::temp_path("unknown_binary.ply");
    write_bytes(path, std::string(head) + b.data);
    const CloudFile file = read_ply(path);
    EXPECT_EQ(file.info.fields, fields);
    ASSERT_EQ(file.cloud.size(), 2u);
    EXPECT_EQ(file.cloud.positions.row(0), Eigen::RowVector3f(1, 2, 3));
    EXPECT_EQ(file.cloud.positions.row(1), Eigen::RowVector3f(4, 5, 6));
    ASSERT_EQ(file.faces.rows(), 1);
    EXPECT_EQ(file.faces.row(0), (Eigen::Matrix<std::int32_t, 1, 3>(0, 1, 0)));
  }
}

TEST(Ply, PointCloudWithoutFaceElementHasNoFaces) {
  const std::string path = test::temp_path("points.ply");
  write_bytes(path, std::string(kAsciiHead) + "end_header\n1 2 3\n4 5 6\n7 8 9\n");
  const CloudFile file = read_ply(path);
  EXPECT_EQ(file.cloud.size(), 3u);
  EXPECT_EQ(file.faces.rows(), 0);
  EXPECT_EQ(file.cloud.positions(2, 1), 8.0f);
}

TEST(PlyMalformed, HeaderErrorsNameTheFileLineAndExpectation) {
  expect_ply_error("empty.ply", "", {"line 1", "expected \"ply\""});
  expect_ply_error("not_ply.ply", "solid cube\nfacet normal 0 0 1\n", {"line 1", "expected \"ply\"", "not a PLY file"});
  expect_ply_error("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n", {"end_header"});
  expect_ply_error("format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n",
                   {"line 2", "unknown format \"binary_middle_endian\"", "binary_little_endian"});
  expect_ply_error("no_format.ply", "ply\nelement vertex 0\nproperty float x\nend_header\n", {"no \"format\" line"});
  expect_ply_error("garbage.ply", "ply\nformat ascii 1.0\nthis is not a header\nend_header\n",
                   {"line 3", "unexpected header line", "\"this\""});
  expect_ply_error("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
                   {"line 4", "unknown property type \"float128\""});
  expect_ply_error("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n", {"line 3", "before any \"element\""});
  expect_ply_error("negative.ply", "ply\nformat ascii 1.0\nelement vertex -5\nproperty float x\nend_header\n",
                   {"line 3", "negative count"});
  expect_ply_error("count.ply", "ply\nformat ascii 1.0\nelement vertex many\nend_header\n",
                   {"line 3", "expected a whole number", "\"many\""});
  expect_ply_error("no_z.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
                   {"line 3", "no z property", "x, y and z are required"});
  expect_ply_error("no_vertex.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
                   {"no \"element vertex\""});
  expect_ply_error("float_count.ply",
                   "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty list float int l\nend_header\n",
                   {"line 5", "must be an integer type"});
  expect_ply_error("float_index.ply",
                   "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 0\nproperty list uchar float vertex_indices\nend_header\n",
                   {"line 7", "integer type"});
}

TEST(PlyMalformed, AsciiBodyErrorsNameTheLine) {
  const std::string head = std::string(kAsciiHead) + "end_header\n";  // data starts on line 8
  expect_ply_error("few.ply", head + "1 2 3\n4 5\n7 8 9\n", {"line 9", "vertex 1 has too few values", "property z"});
  expect_ply_error("many.ply", head + "1 2 3\n4 5 6 6.5\n7 8 9\n", {"line 9", "vertex 1 has more values", "\"6.5\""});
  // Found by fuzz/fuzz_ply: the extra token is quoted escaped, not as its raw non-UTF-8 bytes.
  expect_ply_error("extra_byte.ply", head + "1 2 3\n4 5 6 \xa2" "0\n7 8 9\n", {"line 9", "vertex 1 has more values", "\"\\xA20\""});
  expect_ply_error("nan_text.ply", head + "1 2 3\n4 abc 6\n7 8 9\n", {"line 9", "expected a number", "property y", "\"abc\""});
  expect_ply_error("short.ply", head + "1 2 3\n4 5 6\n", {"truncated", "expected 3 vertices", "after vertex 1", "line 9"});
  expect_ply_error("extra.ply", head + "1 2 3\n4 5 6\n7 8 9\n10 11 12\n", {"line 11", "unexpected data after the last element"});
  expect_ply_error("nan.ply", head + "1 2 3\nnan 5 6\n7 8 9\n", {"line 9", "vertex 1", "NaN or infinite coordinate"});
  expect_ply_error("inf.ply", head + "1 2 3\n4 5 6\n7 8 1e39\n", {"line 10", "vertex 2", "NaN or infinite coordinate"});
  expect_ply_error("huge.ply",
                   "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\n"
                   "end_header\n1 2 3\n",
                   {"truncated", "expected 1000000000000 vertices", "after vertex 0"});

  const std::string normals_head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  expect_ply_error("bad_normal.ply", normals_head + "0 0 0 0 0 1\n0 0 0 inf 0 0\n", {"line 12", "vertex 1", "NaN or infinite normal"});

  const std::string face_head = std::string(kAsciiHead) + "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n";  // lines 10-12, the face is on line 13
  expect_ply_error("range.ply", face_head + vertices + "3 0 1 7\n", {"line 13", "face 0 names vertex 7", "out of range", "3 vertices"});
  expect_ply_error("minus.ply", face_head + vertices + "3 0 -1 2\n", {"line 13", "face 0 names vertex -1"});
  expect_ply_error("two.ply", face_head + vertices + "2 0 1\n", {"line 13", "face 0 has 2 vertex indices", "at least 3"});
  expect_ply_error("neg_len.ply", face_head + vertices + "-3 0 1 2\n", {"line 13", "negative length"});
  expect_ply_error("short_face.ply", face_head + vertices + "4 0 1 2\n", {"line 13", "face 0 has too few values"});
  expect_ply_error("no_face.ply", face_head + vertices, {"truncated", "expected 1 faces", "before the first face"});
}

TEST(PlyMalformed, TruncatedBinaryNamesTheLastCompleteVertexAndByte) {
  const PointCloud cloud = test::sphere_cloud(1000);
  PointCloud positions_only;
  positions_only.positions = cloud.positions;
  const std::string full = test::temp_path("full.ply");
  write_ply(full, positions_only);
  const std::string bytes = read_bytes(full);
  const std::size_t body = bytes.find("end_header\n") + 11;
  ASSERT_EQ(bytes.size(), body + 1000 * 12);
  const std::string cut = test::temp_path("cut.ply");
  const std::size_t size = body + 437 * 12 + 5;  // 437 whole vertices and part of the next
  write_bytes(cut, bytes.substr(0, size));
  expect_error([&] { read_ply(cut); }, {cut, "truncated", "expected 1000 vertices", "after vertex 436",
                                        "at byte " + std::to_string(size)});
}

TEST(PlyMalformed, BinaryBodyErrorsNameTheByte) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  auto vertices = [](float bad_normal) {
    Bytes b;
    for (int i = 0; i < 3; ++i) b.put(float(i)).put(0.0f).put(0.0f).put(0.0f).put(i == 2 ? bad_normal : 1.0f).put(0.0f);
    return b;
  };
  {
    Bytes b = vertices(std::numeric_limits<float>::quiet_NaN());
    b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
    b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
    expect_ply_error("nan_normal.ply", head + b.data,
                     {"vertex 2", "NaN or infinite normal", "byte " + std::to_string(head.size() + 2 * 24)});
  }
  {
    Bytes b = vertices(1.0f);
    b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
    b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(3).put<std::int32_t>(2);
    expect_ply_error("range.ply", head + b.data,
                     {"face 1 names vertex 3", "out of range", "byte " + std::to_string(head.size() + 72 + 13 + 5)});
  }
  {
    Bytes b = vertices(1.0f);
    b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
    b.put<std::uint8_t>(1).put<std::int32_t>(0);
    expect_ply_error("one.ply", head + b.data, {"face 1 has 1 vertex indices", "at least 3"});
  }
  {
    Bytes b = vertices(1.0f);
    b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
    b.put<std::uint8_t>(3).put<std::int32_t>(0);  // cut inside face 1
    expect_ply_error("cut_face.ply", head + b.data, {"truncated", "expected 2 faces", "after face 0"});
  }
  {
    Bytes b = vertices(1.0f);
    b.data.resize(50);
    expect_ply_error("cut_vertex.ply", head + b.data, {"truncated", "expected 3 vertices", "after vertex 1"});
  }
}

TEST(PlyMalformed, HugeCountsFailCleanlyWithoutAllocating) {
  Bytes b;
  b.put(1.0f).put(2.0f).put(3.0f);
  expect_ply_error("huge_vertices.ply",
                   "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n" + b.data,
                   {"truncated", "expected 1000000000000 vertices", "after vertex 0"});
  expect_ply_error("huge_faces.ply",
                   "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 4000000000000000000\n"
                   "property list uchar int vertex_indices\nend_header\n" + b.data,
                   {"truncated", "expected 4000000000000000000 faces", "before the first face"});
  expect_ply_error("huge_other.ply",
                   "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                   "property float y\nproperty float z\nelement grid 18446744073709551615\nproperty list uchar int l\n"
                   "property double d\nend_header\n" + b.data,
                   {"truncated", "expected 18446744073709551615 grid elements"});
  expect_ply_error("overflow.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nend_header\n",
                   {"line 3", "expected a whole number"});
}

TEST(PlyMalformed, MissingFileNamesIt) {
  const std::string path = test::temp_path("absent.ply");
  expect_error([&] { read_ply(path); }, {path, "no such file"});
}

TEST(PlyRealData, StanfordBunnyMesh) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bun_zipper.ply");
  const CloudFile file = read_ply(path);
  EXPECT_EQ(file.info.format, "ply ascii");
  EXPECT_EQ(file.info.fields, (std::vector<std::string>{"x", "y", "z", "confidence", "intensity"}));
  EXPECT_EQ(file.cloud.size(), 35947u);
  EXPECT_EQ(file.faces.rows(), 69451);
  EXPECT_EQ(file.cloud.positions.row(0), Eigen::RowVector3f(-0.0378297f, 0.12794f, 0.00447467f));
  const auto box = bounding_box(file.cloud.positions);
  EXPECT_GT(box.extent().maxCoeff(), 0.1f);
  EXPECT_LT(box.extent().maxCoeff(), 0.2f);
  EXPECT_GE(file.faces.minCoeff(), 0);
  EXPECT_LT(file.faces.maxCoeff(), 35947);
}

TEST(PlyRealData, RawRangeScanSkipsItsRangeGrid) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bun000_scan.ply");
  const long long declared = header_vertex_count(path);
  ASSERT_GT(declared, 30000);
  const CloudFile file = read_ply(path);
  EXPECT_EQ(static_cast<long long>(file.cloud.size()), declared);
  EXPECT_EQ(file.faces.rows(), 0);  // range_grid lists are not faces
  EXPECT_EQ(file.cloud.positions.row(0), Eigen::RowVector3f(-0.06325f, 0.0359793f, 0.0420873f));
}

TEST(PlyRealData, PclCubeBinary) {
  INFERMOD_REQUIRE_SHARED(path, "pcl/cube.ply");
  const CloudFile file = read_ply(path);
  EXPECT_EQ(file.info.format, "ply binary_little_endian");
  EXPECT_EQ(file.cloud.size(), 24u);
  EXPECT_EQ(file.faces.rows(), 12);
  EXPECT_FLOAT_EQ(file.cloud.positions.cwiseAbs().maxCoeff(), 1.0f);
}

TEST(PlyRealData, TabletopRgbdFrameWithExtraUshorts) {
  INFERMOD_REQUIRE_SHARED(path, "tabletop/tabletop_000000.ply");
  const long long declared = header_vertex_count(path);
  const CloudFile file = read_ply(path);
  EXPECT_EQ(static_cast<long long>(file.cloud.size()), declared);
  ASSERT_TRUE(file.cloud.has_colors());
  EXPECT_GE(file.cloud.colors.minCoeff(), 0.0f);
  EXPECT_LE(file.cloud.colors.maxCoeff(), 1.0f);
  EXPECT_GT(file.cloud.colors.maxCoeff(), 0.5f);
}
