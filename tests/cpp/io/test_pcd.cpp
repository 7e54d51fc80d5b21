#include <liblzf/lzf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "infermod/base/error.h"
#include "infermod/io/pcd.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

std::string write_bytes(const std::string& name, const std::string& bytes) {
  const std::string path = test::temp_path(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

float float_bits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// The message of the Error that reading path throws, or "" when it does not throw.
std::string read_error(const std::string& path) {
  try {
    read_pcd(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

const char* kXyzHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

}  // namespace

TEST(PcdRead, AsciiWithNormalsColorCommentsAndSkippedFields) {
  const std::string path = write_bytes("a.pcd",
                                       "# written by hand\n"
                                       "VERSION 0.7\n"
                                       "FIELDS x y z rgb normal_x normal_y normal_z hist\n"
                                       "SIZE 4 4 4 4 4 4 4 4\n"
                                       "TYPE F F F U F F F F\n"
                                       "COUNT 1 1 1 1 1 1 1 3\n"
                                       "WIDTH 2\nHEIGHT 1\n"
                                       "VIEWPOINT 1.5 -2 3 1 0 0 0\n"
                                       "POINTS 2\n"
                                       "DATA ascii\n"
                                       "1 2 3 16711680 0 0 1 9 9 9\n"
                                       "-0.5 1e-3 +7 8421631 1 0 0 7 7 7\n");
  const CloudFile f = read_pcd(path);
  ASSERT_EQ(f.cloud.size(), 2u);
  EXPECT_EQ(f.info.format, "pcd ascii");
  EXPECT_EQ(f.info.fields, (std::vector<std::string>{"x", "y", "z", "rgb", "normal_x", "normal_y", "normal_z", "hist"}));
  EXPECT_EQ(f.info.width, 0u);
  EXPECT_EQ(f.info.dropped_invalid, 0u);
  EXPECT_EQ(f.cloud.positions.row(1), Eigen::RowVector3f(-0.5f, 1e-3f, 7.0f));
  EXPECT_EQ(f.cloud.normals.row(0), Eigen::RowVector3f(0, 0, 1));
  EXPECT_EQ(f.cloud.normals.row(1), Eigen::RowVector3f(1, 0, 0));
  EXPECT_EQ(f.cloud.colors.row(0), Eigen::RowVector3f(1, 0, 0));                       // 0xFF0000
  EXPECT_EQ(f.cloud.colors.row(1), Eigen::RowVector3f(128 / 255.0f, 128 / 255.0f, 1));  // 0x8080FF
  ASSERT_TRUE(f.cloud.viewpoint.has_value());
  EXPECT_EQ(*f.cloud.viewpoint, Eigen::Vector3f(1.5f, -2, 3));
}

TEST(PcdRead, AsciiFloatRgbWrittenAsInteger) {
  // PCL writes a TYPE F rgb field as its uint32 bit pattern in ascii files.
  const std::string path = write_bytes("a.pcd",
                                       "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nHEIGHT 1\n"
                                       "POINTS 1\nDATA ascii\n0 0 0 65280\n");
  const CloudFile f = read_pcd(path);
  EXPECT_EQ(f.cloud.colors.row(0), Eigen::RowVector3f(0, 1, 0));
  EXPECT_FALSE(f.cloud.has_normals());
  EXPECT_FALSE(f.cloud.viewpoint.has_value());
}

TEST(PcdRead, BinaryWithPaddingRgbaAndHistogramSkipped) {
  std::string s =
      "VERSION 0.7\nFIELDS x _ y z rgba fpfh\nSIZE 4 1 8 4 4 4\nTYPE F U F F U F\nCOUNT 1 3 1 1 1 33\n"
      "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n";
  const std::uint32_t rgba[3] = {0xFF102030u, 0x00FFFFFFu, 0x80000001u};
  for (int i = 0; i < 3; ++i) {
    put<float>(s, 1.0f + i);
    s.append(3, '\x7f');
    put<double>(s, -0.25 * i);
    put<float>(s, 100.0f * i);
    put<std::uint32_t>(s, rgba[i]);
    for (int k = 0; k < 33; ++k) put<float>(s, std::numeric_limits<float>::quiet_NaN());  // skipped, so harmless
  }
  const CloudFile f = read_pcd(write_bytes("b.pcd", s));
  EXPECT_EQ(f.info.format, "pcd binary");
  ASSERT_EQ(f.cloud.size(), 3u);
  EXPECT_EQ(f.info.dropped_invalid, 0u);
  EXPECT_EQ(f.cloud.positions.row(2), Eigen::RowVector3f(3.0f, -0.5f, 200.0f));
  EXPECT_EQ(f.cloud.colors.row(0), Eigen::RowVector3f(16 / 255.0f, 32 / 255.0f, 48 / 255.0f));
  EXPECT_EQ(f.cloud.colors.row(1), Eigen::RowVector3f(1, 1, 1));
  EXPECT_EQ(f.cloud.colors.row(2), Eigen::RowVector3f(0, 0, 1 / 255.0f));
  EXPECT_EQ(*f.cloud.viewpoint, Eigen::Vector3f::Zero());
}

// An organized 3 x 2 cloud with two missing pixels, compressed here with liblzf directly.
std::string organized_compressed_pcd(std::uint32_t* uncompressed_override = nullptr, bool corrupt = false) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float x[6] = {0, 1, nan, 3, 4, 5}, y[6] = {0, 0, nan, 1, 1, 1}, z[6] = {2, 2, nan, 2, 2, nan};
  std::string payload;  // column-major: all x, then all y, all z, all rgb
  for (float v : x) put(payload, v);
  for (float v : y) put(payload, v);
  for (float v : z) put(payload, v);
  for (int i = 0; i < 6; ++i) put<float>(payload, float_bits(0x00010203u * static_cast<std::uint32_t>(i)));
  std::string packed(payload.size() * 2 + 64, '\0');
  const unsigned n = lzf_compress(payload.data(), static_cast<unsigned>(payload.size()), packed.data(),
                                  static_cast<unsigned>(packed.size()));
  packed.resize(n);
  if (corrupt) packed[0] = '\xff';  // a back-reference before the start of the output
  std::string s =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 2\n"
      "VIEWPOINT 0.5 0 0 1 0 0 0\nPOINTS 6\nDATA binary_compressed\n";
  put<std::uint32_t>(s, n);
  put<std::uint32_t>(s, uncompressed_override ? *uncompressed_override : static_cast<std::uint32_t>(payload.size()));
  return s + packed;
}

TEST(PcdRead, BinaryCompressedOrganizedDropsNaNPixels) {
  const CloudFile f = read_pcd(write_bytes("c.pcd", organized_compressed_pcd()));
  EXPECT_EQ(f.info.format, "pcd binary_compressed");
  EXPECT_EQ(f.info.width, 3u);
  EXPECT_EQ(f.info.height, 2u);
  EXPECT_EQ(f.info.dropped_invalid, 2u);
  ASSERT_EQ(f.cloud.size(), 4u);
  EXPECT_EQ(f.cloud.positions.row(2), Eigen::RowVector3f(3, 1, 2));  // pixel 3: pixel 2 was dropped
  EXPECT_EQ(f.cloud.positions.row(3), Eigen::RowVector3f(4, 1, 2));
  EXPECT_EQ(f.cloud.colors.row(2), Eigen::RowVector3f(3 / 255.0f, 6 / 255.0f, 9 / 255.0f));  // 0x030609
  EXPECT_EQ(*f.cloud.viewpoint, Eigen::Vector3f(0.5f, 0, 0));
}

TEST(PcdRead, NaNNormalDropsThePoint) {
  const std::string path = write_bytes("a.pcd",
                                       "VERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\n"
                                       "TYPE F F F F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                                       "1 1 1 nan nan nan\n2 2 2 0 1 0\n");
  const CloudFile f = read_pcd(path);
  ASSERT_EQ(f.cloud.size(), 1u);
  EXPECT_EQ(f.info.dropped_invalid, 1u);
  EXPECT_EQ(f.cloud.normals.row(0), Eigen::RowVector3f(0, 1, 0));
}

TEST(PcdRead, ZeroPointsIsAnEmptyCloud) {
  EXPECT_EQ(read_pcd(write_bytes("e.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\n"
                                          "POINTS 0\nDATA binary\n"))
                .cloud.size(),
            0u);
}

TEST(PcdRead, OldVersionWithoutCountOrViewpoint) {
  const CloudFile f = read_pcd(write_bytes("v5.pcd", "VERSION .5\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n"
                                                     "HEIGHT 1\nPOINTS 1\nDATA ascii\n0.25 0.5 1\n"));
  EXPECT_EQ(f.cloud.positions.row(0), Eigen::RowVector3f(0.25f, 0.5f, 1));
}

TEST(PcdErrors, HeaderProblemsAreNamed) {
  EXPECT_CONTAINS(read_error(write_bytes("1.pcd", "VERSION 0.7\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n")),
                  "lacks the FIELDS line");
  EXPECT_CONTAINS(read_error(write_bytes("2.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n")),
                  "SIZE has 2 entries for 3 FIELDS");
  EXPECT_CONTAINS(read_error(write_bytes("3.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nDATA ascii\n")),
                  "COUNT has 2 entries");
  // Found by fuzz_pcd: an unused field of COUNT 1888888888888888888 made the ASCII reader lay out
  // that many columns (minutes, then out of memory) instead of refusing it.
  EXPECT_CONTAINS(read_error(write_bytes("3b.pcd", "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1888888888888888888\n"
                                                   "WIDTH 1\nHEIGHT 1\nDATA ascii\n0 0 0 1\n")),
                  "field 'rgb' has COUNT 1888888888888888888; at most 1048576 values per field are read");
  EXPECT_CONTAINS(read_error(write_bytes("4.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n")),
                  "POINTS 3 differs from WIDTH 2 x HEIGHT 2");
  EXPECT_CONTAINS(read_error(write_bytes("5.pcd", "FIELDS x y w\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n")),
                  "lack 'z'");
  EXPECT_CONTAINS(read_error(write_bytes("6.pcd", "FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n")),
                  "field 'z' has TYPE F SIZE 3");
  EXPECT_CONTAINS(read_error(write_bytes("7.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n")), "no DATA line");
  EXPECT_CONTAINS(read_error(write_bytes("8.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F D\nWIDTH 1\nHEIGHT 1\nDATA ascii\n")),
                  "line 3: TYPE expects F, I or U, found 'D'");
  EXPECT_CONTAINS(read_error(test::temp_path("absent.pcd")), "no such file");
}

TEST(PcdErrors, AsciiBodyProblemsNameTheLine) {
  const std::string head = std::string(kXyzHeader) + "DATA ascii\n";  // lines 1-9; data from line 10
  EXPECT_CONTAINS(read_error(write_bytes("1.pcd", head + "1 2 3\n4 5\n")), "line 11: expected 3 values, found 2");
  EXPECT_CONTAINS(read_error(write_bytes("2.pcd", head + "1 2 3\n4 five 6\n")), "line 11: expected a number in column 2, found 'five'");
  EXPECT_CONTAINS(read_error(write_bytes("3.pcd", head + "1 2 3\n4 inf 6\n")), "line 11: y is infinite");
  EXPECT_CONTAINS(read_error(write_bytes("4.pcd", head + "1 2 3\n")), "found 1 of 2 points");
  // A count the file cannot possibly hold is refused before anything is allocated.
  EXPECT_CONTAINS(read_error(write_bytes("5.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000000\nHEIGHT 1000\n"
                                                  "DATA ascii\n1 2 3\n")),
                  "cannot fit");
}

TEST(PcdErrors, BinaryBodyProblemsNameTheOffset) {
  std::string s = std::string(kXyzHeader) + "DATA binary\n";
  const std::size_t data_at = s.size();
  for (float v : {1.0f, 2.0f, 3.0f, 4.0f, 5.0f}) put(s, v);  // one float short of two points
  const std::string msg = read_error(write_bytes("1.pcd", s));
  EXPECT_CONTAINS(msg, "truncated");
  EXPECT_CONTAINS(msg, "byte offset " + std::to_string(data_at));
  put(s, std::numeric_limits<float>::infinity());
  EXPECT_CONTAINS(read_error(write_bytes("2.pcd", s)), "point 1 (byte offset " + std::to_string(data_at + 12) + "): z is infinite");
  EXPECT_CONTAINS(read_error(write_bytes("3.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000\nHEIGHT 1000000\n"
                                                  "DATA binary\n")),
                  "truncated");
}

TEST(PcdErrors, CompressedProblems) {
  std::uint32_t wrong = 95;
  EXPECT_CONTAINS(read_error(write_bytes("1.pcd", organized_compressed_pcd(&wrong))), "uncompressed size 95 differs from the 96 bytes");
  EXPECT_CONTAINS(read_error(write_bytes("2.pcd", organized_compressed_pcd(nullptr, true))), "LZF decompression");
  std::string cut = organized_compressed_pcd();
  cut.resize(cut.size() - 3);
  EXPECT_CONTAINS(read_error(write_bytes("3.pcd", cut)), "truncated: compressed size");
  // A tiny stream claiming a huge payload is refused before allocating it.
  std::string s = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 300000000\nHEIGHT 1\nDATA binary_compressed\n";
  put<std::uint32_t>(s, 4);
  put<std::uint32_t>(s, 3600000000u);
  s += "abcd";
  EXPECT_CONTAINS(read_error(write_bytes("4.pcd", s)), "cannot hold");
  EXPECT_CONTAINS(read_error(write_bytes("5.pcd", std::string(kXyzHeader) + "DATA binary_compressed\n\x01")), "8-byte");
}

TEST(PcdWrite, RoundTripsEveryEncoding) {
  PointCloud c = test::sphere_cloud(500, 2.0f, Eigen::Vector3f(1, -2, 3));
  c.colors.resize(500, 3);
  for (int i = 0; i < 500; ++i) c.colors.row(i) = Eigen::RowVector3f(i % 256, (3 * i) % 256, 255 - i % 256) / 255.0f;
  c.viewpoint = Eigen::Vector3f(0.1f, 0.2f, 0.3f);
  for (PcdEncoding e : {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
    const std::string path = test::temp_path("round.pcd");
    write_pcd(path, c, e);
    const CloudFile f = read_pcd(path);
    EXPECT_EQ(f.info.fields, (std::vector<std::string>{"x", "y", "z", "normal_x", "normal_y", "normal_z", "rgb"}));
    ASSERT_EQ(f.cloud.size(), 500u);
    EXPECT_EQ(f.cloud.positions, c.positions);  // ascii uses shortest round-trip text, so exact too
    EXPECT_EQ(f.cloud.normals, c.normals);
    EXPECT_LT((f.cloud.colors - c.colors).cwiseAbs().maxCoeff(), 1e-6f);
    EXPECT_EQ(*f.cloud.viewpoint, *c.viewpoint);
  }
}

TEST(PcdWrite, PacksRgbAsFloatBits) {
  PointCloud c;
  c.positions = Points::Zero(1, 3);
  c.colors.resize(1, 3);
  c.colors << 1.0f, 0.5f, 0.0f;  // 0.5 * 255 = 127.5 rounds to 128
  const std::string path = test::temp_path("rgb.pcd");
  write_pcd(path, c, PcdEncoding::Binary);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_CONTAINS(bytes, "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\n");
  std::uint32_t packed;
  std::memcpy(&packed, bytes.data() + bytes.size() - 4, 4);
  EXPECT_EQ(packed, 0x00FF8000u);
}

TEST(PcdWrite, EmptyCloudRoundTrips) {
  for (PcdEncoding e : {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
    const std::string path = test::temp_path("empty.pcd");
    write_pcd(path, PointCloud(), e);
    EXPECT_EQ(read_pcd(path).cloud.size(), 0u);
  }
}

TEST(PcdRealData, MilkCarton) {
  INFERMOD_REQUIRE_SHARED(path, "pcl/milk.pcd");
  const CloudFile f = read_pcd(path);
  EXPECT_EQ(f.cloud.size(), 13704u);
  EXPECT_EQ(f.info.format, "pcd binary_compressed");
  EXPECT_FALSE(f.cloud.has_colors());
  EXPECT_TRUE(f.cloud.positions.allFinite());
  // A milk carton seen by a Kinect: within a meter or two of the camera, in front of it.
  EXPECT_GT(f.cloud.positions.col(2).minCoeff(), 0.3f);
  EXPECT_LT(f.cloud.positions.col(2).maxCoeff(), 2.0f);
}

TEST(PcdRealData, OrganizedKinectScene) {
  INFERMOD_REQUIRE_SHARED(path, "pcl/milk_cartoon_all_small_clorox.pcd");
  const CloudFile f = read_pcd(path);
  EXPECT_EQ(f.cloud.size(), 241407u);
  EXPECT_EQ(f.info.dropped_invalid, 307200u - 241407u);
  EXPECT_EQ(f.info.width, 640u);
  EXPECT_EQ(f.info.height, 480u);
  EXPECT_EQ(f.info.fields, (std::vector<std::string>{"x", "y", "z", "rgba"}));
  ASSERT_TRUE(f.cloud.has_colors());
  EXPECT_GE(f.cloud.colors.minCoeff(), 0.0f);
  EXPECT_LE(f.cloud.colors.maxCoeff(), 1.0f);
  EXPECT_GT(f.cloud.colors.col(0).mean(), 0.05f);  // a real photo, not all black
}

TEST(PcdRealData, StereoMugScene) {
  INFERMOD_REQUIRE_SHARED(path, "pcl/table_scene_mug_stereo_textured.pcd");
  const CloudFile f = read_pcd(path);
  // Counted independently with a pure-Python LZF decoder and numpy (finite x, y and z); the
  // same script gives the manifest's 241,407 for the Kinect scene.
  EXPECT_EQ(f.cloud.size(), 209280u);
  EXPECT_EQ(f.cloud.size() + f.info.dropped_invalid, 307200u);
  EXPECT_EQ(*f.cloud.viewpoint, Eigen::Vector3f::Zero());
}

TEST(PcdRealData, BunnyScans) {
  INFERMOD_REQUIRE_SHARED(bun0, "bunny/bun0.pcd");
  INFERMOD_REQUIRE_SHARED(bun4, "bunny/bun4.pcd");
  const CloudFile a = read_pcd(bun0);
  EXPECT_EQ(a.cloud.size(), 397u);
  ASSERT_TRUE(a.cloud.has_normals());
  for (Eigen::Index i = 0; i < a.cloud.normals.rows(); ++i) EXPECT_NEAR(a.cloud.normals.row(i).norm(), 1.0f, 1e-3f);
  EXPECT_FLOAT_EQ(a.cloud.positions(0, 0), 0.0054215998f);
  const CloudFile b = read_pcd(bun4);
  EXPECT_EQ(b.cloud.size(), 361u);
  EXPECT_FLOAT_EQ(b.cloud.positions(1, 1), 0.12201f);
}

TEST(PcdWrite, OrganizedRoundTripKeepsTheGridAndTheViewpoint) {
  // A 4x3 grid, pixels 1 and 6 without a return.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Points grid(12, 3);
  for (int i = 0; i < 12; ++i) grid.row(i) << 0.1f * i, -0.2f * i, 1.0f + 0.01f * i;
  grid.row(1).setConstant(nan), grid.row(6).setConstant(nan);
  const Eigen::Vector3f origin(0.5f, -1.25f, 2.0f);
  const Eigen::Quaternionf q(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
  for (PcdEncoding e : {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
    const std::string path = test::temp_path("organized.pcd");
    write_organized_pcd(path, grid, 4, 3, origin, q, e);
    const CloudFile f = read_pcd(path);
    EXPECT_EQ(f.info.width, 4u);
    EXPECT_EQ(f.info.height, 3u);
    EXPECT_EQ(f.info.dropped_invalid, 2u);
    ASSERT_EQ(f.cloud.size(), 10u);
    for (int i = 0, j = 0; i < 12; ++i)
      if (i != 1 && i != 6) {
        EXPECT_EQ(f.cloud.positions.row(j++), grid.row(i)) << "pixel " << i;
      }
    ASSERT_TRUE(f.cloud.viewpoint);
    EXPECT_EQ(*f.cloud.viewpoint, origin);
    ASSERT_TRUE(f.info.viewpoint_orientation);
    EXPECT_NEAR((*f.info.viewpoint_orientation - Eigen::Vector4f(q.w(), q.x(), q.y(), q.z())).norm(), 0, 1e-6);
  }
  // A pixel that is half NaN is neither a point nor a missing return.
  grid(3, 1) = nan;
  EXPECT_CONTAINS(std::string([&] {
                    try {
                      write_organized_pcd(test::temp_path("bad.pcd"), grid, 4, 3, origin, q);
                    } catch (const Error& e) {
                      return std::string(e.what());
                    }
                    return std::string();
                  }()),
                  "pixel 3");
  EXPECT_THROW(write_organized_pcd(test::temp_path("bad.pcd"), grid.topRows(11), 4, 3, origin, q), Error);
}

TEST(PcdErrors, NumbersBeyondFloatRangeAreErrorsNotZeros) {
  const std::string head = std::string(kXyzHeader) + "DATA ascii\n";
  EXPECT_CONTAINS(read_error(write_bytes("big.pcd", head + "1 2 3\n4 1e400 6\n")), "line 11: column 2 is 1e400, beyond the range of a 32-bit float");
  EXPECT_CONTAINS(read_error(write_bytes("big2.pcd", head + "1 2 3\n4 -3e38 6e38\n")), "line 11: column 3 is 6e38");
}

TEST(PcdErrors, FieldNamesThatAreNotTextNameTheFile) {
  const std::string header = "VERSION 0.7\nFIELDS x y z in\xFFtensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                             "POINTS 1\nDATA ascii\n1 2 3 4\n";
  const std::string path = write_bytes("name.pcd", header);
  const std::string e = read_error(path);
  EXPECT_CONTAINS(e, path + ": line 2: field name 'in\\xFFtensity' is not plain text");
}

TEST(PcdRead, UnorganizedNaNPointsAreCounted) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n";
  const CloudFile f = read_pcd(write_bytes("nan.pcd", head + "1 2 3\nnan nan nan\n4 5 6\n"));
  EXPECT_EQ(f.cloud.size(), 2u);
  EXPECT_EQ(f.info.dropped_invalid, 1u);
}
