#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/geometry/bounds.h"
#include "infermod/io/obj.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

/// Writes text to a fresh .obj and expects read_obj to fail naming the file and every part.
void expect_obj_error(const std::string& name, const std::string& text, std::vector<std::string> parts) {
  const std::string path = test::temp_path(name);
  write_text(path, text);
  parts.push_back(path);
  try {
    read_obj(path);
    ADD_FAILURE() << name << ": no infermod::Error thrown";
  } catch (const Error& e) {
    const std::string message = e.what();
    for (const auto& part : parts) EXPECT_NE(message.find(part), std::string::npos) << "\"" << part << "\" not in: " << message;
  }
}

using Row = Eigen::Matrix<std::int32_t, 1, 3>;

const char* kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

}  // namespace

TEST(Obj, ReadsEveryCornerFormNegativeIndicesAndPolygons) {
  const std::string path = test::temp_path("forms.obj");
  write_text(path,
             "# a comment\nmtllib m.mtl\no thing\ng group\ns 1\nusemtl red\n"
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0 1.0\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
             "f 1 2 3\n"
             "f 1/1 2/2 3/3\n"
             "f 1//1 3//1 4//1\n"
             "f 1/1/1 2/2/1 3/3/1\n"
             "f -5 -4 -1\n"
             "f 1 2 5 3 4\n"
             "l 1 2\n");
  const Mesh mesh = read_obj(path);
  ASSERT_EQ(mesh.vertex_count(), 5u);
  EXPECT_EQ(mesh.vertices.row(4), Eigen::RowVector3f(2, 0, 0));
  ASSERT_EQ(mesh.face_count(), 8u);
  EXPECT_EQ(mesh.faces.row(0), Row(0, 1, 2));
  EXPECT_EQ(mesh.faces.row(1), Row(0, 1, 2));
  EXPECT_EQ(mesh.faces.row(2), Row(0, 2, 3));
  EXPECT_EQ(mesh.faces.row(3), Row(0, 1, 2));
  EXPECT_EQ(mesh.faces.row(4), Row(0, 1, 4));
  EXPECT_EQ(mesh.faces.row(5), Row(0, 1, 4));
  EXPECT_EQ(mesh.faces.row(6), Row(0, 4, 2));
  EXPECT_EQ(mesh.faces.row(7), Row(0, 2, 3));
  EXPECT_EQ(mesh.vertex_normals.rows(), 0);  // some corners name no normal
}

TEST(Obj, VertexNormalsAreTheNormalizedSumOfCornerNormals) {
  const std::string path = test::temp_path("normals.obj");
  write_text(path, std::string(kSquare) + "vn 0 0 2\nvn 1 0 0\nf 1//1 2//1 3//1\nf 1//2 3//2 4//2\n");
  const Mesh mesh = read_obj(path);
  ASSERT_EQ(mesh.vertex_normals.rows(), 4);
  const float h = std::sqrt(0.5f);
  EXPECT_TRUE(mesh.vertex_normals.row(0).isApprox(Eigen::RowVector3f(h, 0, h), 1e-6f)) << mesh.vertex_normals;
  EXPECT_TRUE(mesh.vertex_normals.row(1).isApprox(Eigen::RowVector3f(0, 0, 1), 1e-6f));
  EXPECT_TRUE(mesh.vertex_normals.row(2).isApprox(Eigen::RowVector3f(h, 0, h), 1e-6f));
  EXPECT_TRUE(mesh.vertex_normals.row(3).isApprox(Eigen::RowVector3f(1, 0, 0), 1e-6f));
}

TEST(Obj, ToleratesCrLfTabsTrailingCommentsAndPlusSigns) {
  const std::string path = test::temp_path("crlf.obj");
  write_text(path, "v\t0 0 0\r\nv 1.5e0  +2 -3 # a corner\r\n\r\nv 0\t1 0\r\n  f 1 2 3\t\r\n");
  const Mesh mesh = read_obj(path);
  ASSERT_EQ(mesh.vertex_count(), 3u);
  EXPECT_EQ(mesh.vertices.row(1), Eigen::RowVector3f(1.5f, 2.0f, -3.0f));
  ASSERT_EQ(mesh.face_count(), 1u);
  EXPECT_EQ(mesh.faces.row(0), Row(0, 1, 2));
}

TEST(Obj, RoundTripsWithAndWithoutNormals) {
  Mesh mesh;
  const PointCloud sphere = test::sphere_cloud(30);
  mesh.vertices = sphere.positions;
  mesh.faces.resize(28, 3);
  for (int i = 0; i < 28; ++i) mesh.faces.row(i) << i, i + 1, i + 2;
  const std::string plain = test::temp_path("plain.obj");
  write_obj(plain, mesh);
  Mesh back = read_obj(plain);
  EXPECT_TRUE(back.vertices == mesh.vertices);
  EXPECT_TRUE(back.faces == mesh.faces);
  EXPECT_EQ(back.vertex_normals.rows(), 0);

  mesh.vertex_normals = sphere.normals;
  const std::string with_normals = test::temp_path("normals.obj");
  write_obj(with_normals, mesh);
  back = read_obj(with_normals);
  EXPECT_TRUE(back.vertices == mesh.vertices);
  EXPECT_TRUE(back.faces == mesh.faces);
  ASSERT_EQ(back.vertex_normals.rows(), 30);
  EXPECT_LT((back.vertex_normals - mesh.vertex_normals).cwiseAbs().maxCoeff(), 1e-6f);

  mesh.faces(3, 1) = 30;
  try {
    write_obj(with_normals, mesh);
    ADD_FAILURE() << "a face index out of range was written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("face 3"), std::string::npos) << e.what();
  }
}

TEST(ObjMalformed, ErrorsNameTheFileLineAndExpectation) {
  expect_obj_error("number.obj", "v 0 0 0\nv 1 x 0\n", {"line 2", "expected three numbers", "\"x\""});
  expect_obj_error("short.obj", "v 0 0\n", {"line 1", "expected three numbers", "end of the line"});
  expect_obj_error("extra.obj", "v 0 0 0 abc\n", {"line 1", "expected a number", "\"abc\""});
  expect_obj_error("nan.obj", std::string(kSquare) + "v nan 0 0\nf 1 2 3\n", {"line 5", "vertex 4", "NaN or infinite"});
  expect_obj_error("inf_normal.obj", std::string(kSquare) + "vn 0 inf 0\n", {"line 5", "normal 0", "NaN or infinite"});
  expect_obj_error("range.obj", std::string(kSquare) + "f 1 2 9\n", {"line 5", "vertex 9", "only 4 vertices"});
  expect_obj_error("negative.obj", std::string(kSquare) + "f -1 -2 -5\n", {"line 5", "vertex -5", "only 4 vertices"});
  expect_obj_error("zero.obj", std::string(kSquare) + "f 0 1 2\n", {"line 5", "index 0", "start at 1"});
  expect_obj_error("two.obj", std::string(kSquare) + "f 1 2\n", {"line 5", "2 corners", "at least 3"});
  expect_obj_error("corner.obj", std::string(kSquare) + "f 1/a 2 3\n", {"line 5", "face corner", "\"1/a\""});
  expect_obj_error("normal_range.obj", std::string(kSquare) + "vn 0 0 1\nf 1//1 2//2 3//1\n",
                   {"line 6", "normal 2", "only 1 normal is"});
  expect_obj_error("no_faces.obj", kSquare, {"no faces"});
  expect_obj_error("empty.obj", "", {"no faces"});
}

TEST(ObjRealData, LowResolutionBunny) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bunny_lowres.obj");
  const Mesh mesh = read_obj(path);
  EXPECT_EQ(mesh.vertex_count(), 1839u);
  EXPECT_EQ(mesh.face_count(), 3674u);
  EXPECT_EQ(mesh.vertices.row(0), Eigen::RowVector3f(1.301895f, 0.122622f, 2.550061f));
  EXPECT_EQ(mesh.faces.row(0), Row(2, 1661, 3));
  EXPECT_NO_THROW(validate_mesh(mesh, path.c_str()));
  const auto box = bounding_box(mesh.vertices);
  EXPECT_GT(box.extent().maxCoeff(), 5.0f);
  EXPECT_LT(box.extent().maxCoeff(), 20.0f);
}

TEST(ObjRealData, YcbBananaWithCornerNormals) {
  INFERMOD_REQUIRE_SHARED(path, "ycb/YcbBanana.obj");
  const Mesh mesh = read_obj(path);
  EXPECT_EQ(mesh.face_count(), 15728u);
  EXPECT_EQ(mesh.vertex_count(), 7866u);
  EXPECT_EQ(mesh.vertices.row(0), Eigen::RowVector3f(0.045474f, 0.019245f, 0.025982f));
  EXPECT_EQ(mesh.faces.row(1), Row(3, 1, 0));
  ASSERT_EQ(mesh.vertex_normals.rows(), 7866);
  const Eigen::VectorXf lengths = mesh.vertex_normals.rowwise().norm();
  EXPECT_NEAR(lengths.minCoeff(), 1.0f, 1e-4f);
  EXPECT_NEAR(lengths.maxCoeff(), 1.0f, 1e-4f);
  const auto box = bounding_box(mesh.vertices);
  EXPECT_LT(box.diagonal(), 0.5f);  // meters
}
