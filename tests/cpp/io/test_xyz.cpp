#include <fstream>

#include "infermod/base/error.h"
#include "infermod/io/xyz.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = test::temp_path(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_error(const std::string& path) {
  try {
    read_xyz(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

}  // namespace

TEST(XyzRead, ThreeColumnsWithCommentsCommasAndBlankLines) {
  const CloudFile f = read_xyz(write_text("a.xyz", "# scan\n// exported\n1 2 3\n\n4,5,6\r\n  -7.5 ,\t8e-1 , +9\n"));
  ASSERT_EQ(f.cloud.size(), 3u);
  EXPECT_EQ(f.cloud.positions.row(1), Eigen::RowVector3f(4, 5, 6));
  EXPECT_EQ(f.cloud.positions.row(2), Eigen::RowVector3f(-7.5f, 0.8f, 9));
  EXPECT_FALSE(f.cloud.has_normals());
  EXPECT_FALSE(f.cloud.has_colors());
  EXPECT_EQ(f.info.format, "xyz");
  EXPECT_EQ(f.info.fields, (std::vector<std::string>{"x", "y", "z"}));
}

TEST(XyzRead, SixColumnsOfUnitVectorsAreNormals) {
  const CloudFile f = read_xyz(write_text("n.xyz", "0 0 0 0 0 1\n1 1 1 0.6 0.8 0\n2 2 2 0.577 0.577 0.577\n"));
  ASSERT_TRUE(f.cloud.has_normals());
  EXPECT_FALSE(f.cloud.has_colors());
  EXPECT_EQ(f.cloud.normals.row(1), Eigen::RowVector3f(0.6f, 0.8f, 0));
  EXPECT_NEAR(f.cloud.normals.row(2).norm(), 1.0f, 1e-6f);  // normalized on reading
}

TEST(XyzRead, SixColumnsOtherwiseAreColors) {
  // One row that is not unit length makes the whole file color; values above 1 mean 0..255.
  const CloudFile a = read_xyz(write_text("c.xyz", "0 0 0 0 0 1\n1 1 1 255 128 0\n"));
  ASSERT_TRUE(a.cloud.has_colors());
  EXPECT_FALSE(a.cloud.has_normals());
  EXPECT_EQ(a.cloud.colors.row(0), Eigen::RowVector3f(0, 0, 1 / 255.0f));
  EXPECT_EQ(a.cloud.colors.row(1), Eigen::RowVector3f(1, 128 / 255.0f, 0));
  const CloudFile b = read_xyz(write_text("d.xyz", "0 0 0 0.5 0.25 0\n1 1 1 1 1 1\n"));
  EXPECT_EQ(b.cloud.colors.row(0), Eigen::RowVector3f(0.5f, 0.25f, 0));  // already 0..1
  EXPECT_EQ(b.info.fields, (std::vector<std::string>{"x", "y", "z", "r", "g", "b"}));
}

TEST(XyzRead, FourColumnsIgnoreIntensity) {
  const CloudFile f = read_xyz(write_text("i.xyz", "1 2 3 0.7\n4 5 6 0.1\n"));
  ASSERT_EQ(f.cloud.size(), 2u);
  EXPECT_FALSE(f.cloud.has_colors());
  EXPECT_EQ(f.info.fields.back(), "intensity");
}

TEST(XyzRead, PtsCountLineAndSevenColumns) {
  const CloudFile f = read_xyz(write_text("s.pts", "2\n1 2 3 -1200 10 20 30\n4 5 6 -300 255 0 0\n"));
  ASSERT_EQ(f.cloud.size(), 2u);
  EXPECT_EQ(f.cloud.colors.row(0), Eigen::RowVector3f(10, 20, 30) / 255.0f);
  EXPECT_EQ(f.cloud.positions.row(1), Eigen::RowVector3f(4, 5, 6));
  // r g b before intensity when the 5th to 7th columns cannot be a color.
  const CloudFile g = read_xyz(write_text("t.txt", "1 2 3 10 20 30 -1200\n"));
  EXPECT_EQ(g.cloud.colors.row(0), Eigen::RowVector3f(10, 20, 30) / 255.0f);
  EXPECT_CONTAINS(read_error(write_text("u.pts", "3\n1 2 3 0 1 2 3\n")), "line 1 announces 3 points but the file holds 1");
}

TEST(XyzRead, NineColumnsEitherOrder) {
  const CloudFile a = read_xyz(write_text("a.xyz", "1 2 3 0 1 0 200 100 50\n"));
  EXPECT_EQ(a.cloud.normals.row(0), Eigen::RowVector3f(0, 1, 0));
  EXPECT_EQ(a.cloud.colors.row(0), Eigen::RowVector3f(200, 100, 50) / 255.0f);
  const CloudFile b = read_xyz(write_text("b.xyz", "1 2 3 200 100 50 0 0 -1\n"));
  EXPECT_EQ(b.cloud.normals.row(0), Eigen::RowVector3f(0, 0, -1));
  EXPECT_EQ(b.cloud.colors.row(0), Eigen::RowVector3f(200, 100, 50) / 255.0f);
  EXPECT_CONTAINS(read_error(write_text("c.xyz", "1 2 3 4 5 6 7 8 9\n")), "neither columns 4-6 nor 7-9");
}

TEST(XyzRead, HeaderOfWordsIsSkippedAndChecked) {
  const CloudFile f = read_xyz(write_text("h.csv", "X,Y,Z,Nx,Ny,Nz\n1,2,3,0,0,1\n"));
  ASSERT_EQ(f.cloud.size(), 1u);
  EXPECT_TRUE(f.cloud.has_normals());
  EXPECT_EQ(f.info.fields, (std::vector<std::string>{"X", "Y", "Z", "Nx", "Ny", "Nz"}));
  EXPECT_CONTAINS(read_error(write_text("g.csv", "x y z\n1 2 3 4\n")), "header names 3 columns but line 2 has 4 numbers");
}

TEST(XyzErrors, NameTheLineAndWhatWasExpected) {
  EXPECT_CONTAINS(read_error(write_text("1.xyz", "# c\n1 2 3 0 0 1\n1 2 3 0 0\n")),
                  "line 3: expected 6 numbers like line 2, found 5");
  EXPECT_CONTAINS(read_error(write_text("2.xyz", "1 2\n")), "line 1: expected 3, 4, 6, 7 or 9 numbers");
  EXPECT_CONTAINS(read_error(write_text("3.xyz", "1 2 3\n4 x 6\n")), "line 2: expected a number in column 2, found 'x'");
  EXPECT_CONTAINS(read_error(write_text("4.xyz", "1 2 3\n4 nan 6\n")), "line 2: column 2 is nan; expected a finite number");
  EXPECT_CONTAINS(read_error(write_text("5.xyz", "1 2 3\n4 5 inf\n")), "line 2: column 3 is inf");
  EXPECT_CONTAINS(read_error(write_text("6.xyz", "1 2 3 -5 300 0\n")), "outside 0..255");
  EXPECT_CONTAINS(read_error(test::temp_path("missing.xyz")), "no such file");
}

TEST(XyzWrite, RoundTripsPositionsNormalsAndColors) {
  PointCloud c = test::sphere_cloud(200, 3.0f, Eigen::Vector3f(1, 2, 3));
  c.colors.resize(200, 3);
  for (int i = 0; i < 200; ++i) c.colors.row(i) = Eigen::RowVector3f(i, 255 - i, (7 * i) % 256) / 255.0f;
  const std::string path = test::temp_path("round.xyz");
  write_xyz(path, c);
  const CloudFile f = read_xyz(path);
  ASSERT_EQ(f.cloud.size(), 200u);
  EXPECT_EQ(f.cloud.positions, c.positions);  // shortest round-trip text is exact
  EXPECT_LT((f.cloud.normals - c.normals).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((f.cloud.colors - c.colors).cwiseAbs().maxCoeff(), 1e-6f);

  PointCloud p;
  p.positions.resize(1, 3);
  p.positions << 0.1f, -2.5f, 1e-7f;
  write_xyz(path, p);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "0.1 -2.5 1e-07");
}

TEST(XyzErrors, NumbersBeyondFloatRangeAreErrorsNotZeros) {
  EXPECT_CONTAINS(read_error(write_text("big.xyz", "1 2 3\n4 1e400 6\n")), "line 2: column 2 is 1e400; expected a finite number");
  EXPECT_CONTAINS(read_error(write_text("big.pts", "1\n1e39 2 3\n")), "column 1 is 1e39");
  // An underflow is a rounding to 0, not a corruption: read.
  const PointCloud c = read_xyz(write_text("tiny.xyz", "1e-400 2 3\n")).cloud;
  EXPECT_EQ(c.positions(0, 0), 0.0f);
}

TEST(XyzErrors, QuotedTokensAreEscapedAndCut) {
  const std::string bad = read_error(write_text("bytes.xyz", "1 2 3\n4 \xFF\xFE 6\n"));
  EXPECT_CONTAINS(bad, "found '\\xFF\\xFE'");
  const std::string token(100000, 'q');
  const std::string cut = read_error(write_text("long.xyz", "1 2 3\n4 " + token + " 6\n"));
  EXPECT_CONTAINS(cut, "found '" + std::string(80, 'q') + "...'");
  EXPECT_LT(cut.size(), 400u);
  // A header of names that are not text is refused, naming the file.
  EXPECT_CONTAINS(read_error(write_text("head.xyz", "x y \xC3\x28\n1 2 3\n")), "head.xyz: line 1: expected numbers or column names, found '\\xC3('");
}
