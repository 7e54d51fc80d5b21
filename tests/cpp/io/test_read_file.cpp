#include <fstream>
#include <string>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/io/obj.h"
#include "infermod/io/ply.h"
#include "infermod/io/read_file.h"
#include "test_helpers.h"

using namespace infermod;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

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

PointCloud small_cloud() {
  PointCloud cloud = test::sphere_cloud(20);
  cloud.colors = Points::Constant(20, 3, 0.2f);
  return cloud;
}

const char* kTriangle =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n";

}  // namespace

TEST(ReadFile, PlyBinaryAndAsciiByExtensionCaseInsensitive) {
  const PointCloud cloud = small_cloud();
  for (const bool ascii : {false, true}) {
    const std::string path = test::temp_path(ascii ? "cloud_ascii.PLY" : "cloud.Ply");
    write_point_cloud(path, cloud, ascii);
    const CloudFile file = read_point_cloud(path);
    EXPECT_EQ(file.info.format, ascii ? "ply ascii" : "ply binary_little_endian");
    EXPECT_TRUE(file.cloud.positions == cloud.positions);
    EXPECT_TRUE(file.cloud.normals == cloud.normals);
    EXPECT_EQ(file.faces.rows(), 0);
  }
}

TEST(ReadFile, PcdAndTextListsGoToTheirReaders) {
  const PointCloud cloud = small_cloud();
  const std::string pcd = test::temp_path("cloud.pcd");
  write_point_cloud(pcd, cloud);
  const CloudFile from_pcd = read_point_cloud(pcd);
  EXPECT_EQ(from_pcd.info.format.rfind("pcd", 0), 0u) << from_pcd.info.format;
  EXPECT_EQ(from_pcd.cloud.size(), cloud.size());
  EXPECT_LT((from_pcd.cloud.positions - cloud.positions).cwiseAbs().maxCoeff(), 1e-6f);

  for (const char* name : {"cloud.xyz", "cloud.TXT"}) {
    const std::string path = test::temp_path(name);
    write_point_cloud(path, cloud);
    const CloudFile file = read_point_cloud(path);
    EXPECT_EQ(file.cloud.size(), cloud.size()) << name;
    EXPECT_LT((file.cloud.positions - cloud.positions).cwiseAbs().maxCoeff(), 1e-5f) << name;
  }
}

TEST(ReadFile, RejectsUnknownExtensionsListingTheSupportedOnes) {
  const std::string stl = test::temp_path("model.stl");
  write_text(stl, "solid x\n");
  expect_error([&] { read_point_cloud(stl); }, {stl, "unsupported extension \".stl\"", ".ply", ".pcd", ".xyz", ".csv"});
  expect_error([&] { read_mesh(stl); }, {stl, "\".stl\"", ".obj", ".ply"});
  expect_error([&] { write_point_cloud(stl, small_cloud()); }, {stl, ".stl", ".ply"});
  const std::string bare = test::temp_path("noextension");
  expect_error([&] { read_point_cloud(bare); }, {bare, "no file extension"});
}

TEST(ReadFile, MissingFileAndEmptyCloudAreErrors) {
  const std::string missing = test::temp_path("missing.ply");
  expect_error([&] { read_point_cloud(missing); }, {missing, "no such file"});
  const std::string empty = test::temp_path("empty.ply");
  write_text(empty, "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_EQ(read_ply(empty).cloud.size(), 0u);  // a valid file ...
  expect_error([&] { read_point_cloud(empty); }, {empty, "contains no points"});  // ... but no cloud
}

TEST(ReadFile, MeshFromPlyKeepsFacesAndNormalsAndNeedsFaces) {
  const std::string mesh_path = test::temp_path("triangle.ply");
  write_text(mesh_path, std::string(kTriangle) +
                            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
  const Mesh mesh = read_mesh(mesh_path);
  ASSERT_EQ(mesh.vertex_count(), 3u);
  ASSERT_EQ(mesh.face_count(), 1u);
  EXPECT_EQ(mesh.faces.row(0), (Eigen::Matrix<std::int32_t, 1, 3>(0, 1, 2)));
  ASSERT_EQ(mesh.vertex_normals.rows(), 3);
  EXPECT_EQ(mesh.vertex_normals(2, 2), 1.0f);

  const std::string points_path = test::temp_path("points.ply");
  write_text(points_path, std::string(kTriangle) + "end_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n");
  expect_error([&] { read_mesh(points_path); }, {points_path, "has no faces; a mesh is needed"});
  EXPECT_EQ(read_point_cloud(points_path).cloud.size(), 3u);
}

TEST(ReadFile, MeshFromObj) {
  const std::string path = test::temp_path("quad.OBJ");
  write_text(path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const Mesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.vertex_count(), 4u);
  EXPECT_EQ(mesh.face_count(), 2u);
}

TEST(ReadFile, RealBunnyAsMeshAndAsCloud) {
  INFERMOD_REQUIRE_SHARED(path, "bunny/bun_zipper.ply");
  const Mesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.vertex_count(), 35947u);
  EXPECT_EQ(mesh.face_count(), 69451u);
  EXPECT_EQ(read_point_cloud(path).cloud.size(), 35947u);
  INFERMOD_REQUIRE_SHARED(scan, "bunny/bun000_scan.ply");
  expect_error([&] { read_mesh(scan); }, {scan, "has no faces"});
}
