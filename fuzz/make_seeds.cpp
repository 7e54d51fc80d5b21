// Writes the generated part of the seed corpus: small files in every encoding and layout each
// reader accepts, made by the core's own writers (so they stay valid as the formats evolve).
// Usage: make_seeds <corpus folder>; writes <folder>/<target>/gen_*.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "infermod/eval/result_json.h"
#include "infermod/generate/annotations.h"
#include "infermod/io/obj.h"
#include "infermod/io/pcd.h"
#include "infermod/io/ply.h"
#include "infermod/io/xyz.h"
#include "infermod/scan/scene_json.h"

using namespace infermod;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A unit tetrahedron: 4 points with unit normals and colors, 4 faces (small seeds keep
// libFuzzer's mutations fast).
PointCloud tetra_cloud() {
  PointCloud c;
  c.positions.resize(4, 3);
  c.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  c.normals.resize(4, 3);
  const float s = 1.0f / std::sqrt(3.0f);
  c.normals << -s, -s, -s, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  c.colors.resize(4, 3);
  c.colors << 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5f, 0.5f, 0.5f;
  return c;
}

Faces tetra_faces() {
  Faces f(4, 3);
  f << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds <corpus folder>\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path root = argv[1];
  for (const char* t : {"ply", "pcd", "xyz", "obj", "scene_json", "result_json", "annotations"}) fs::create_directories(root / t);
  const auto at = [&](const char* target, const char* name) { return (root / target / name).string(); };

  const PointCloud full = tetra_cloud();
  PointCloud bare;
  bare.positions = full.positions;
  PointCloud with_normals = bare;
  with_normals.normals = full.normals;
  PointCloud with_colors = bare;
  with_colors.colors = full.colors;

  write_ply(at("ply", "gen_ascii_mesh.ply"), full, tetra_faces(), PlyEncoding::Ascii);
  write_ply(at("ply", "gen_le_mesh.ply"), full, tetra_faces(), PlyEncoding::BinaryLittleEndian);
  write_ply(at("ply", "gen_be_points.ply"), with_normals, Faces(), PlyEncoding::BinaryBigEndian);
  write_ply(at("ply", "gen_ascii_points.ply"), bare, Faces(), PlyEncoding::Ascii);

  write_pcd(at("pcd", "gen_ascii.pcd"), full, PcdEncoding::Ascii);
  write_pcd(at("pcd", "gen_binary.pcd"), with_normals, PcdEncoding::Binary);
  write_pcd(at("pcd", "gen_lzf.pcd"), full, PcdEncoding::BinaryCompressed);
  write_pcd(at("pcd", "gen_lzf_bare.pcd"), bare, PcdEncoding::BinaryCompressed);
  {
    // An organized 3x2 grid with one pixel without a return.
    Points grid(6, 3);
    const float nan = std::nanf("");
    grid << 0, 0, 1, 1, 0, 1, 2, 0, 1, 0, 1, 1, nan, nan, nan, 2, 1, 1;
    write_organized_pcd(at("pcd", "gen_organized_lzf.pcd"), grid, 3, 2, Eigen::Vector3f(0, 0, 0),
                        Eigen::Quaternionf::Identity(), PcdEncoding::BinaryCompressed);
    write_organized_pcd(at("pcd", "gen_organized_ascii.pcd"), grid, 3, 2, Eigen::Vector3f(0.5f, 0, 0),
                        Eigen::Quaternionf::Identity(), PcdEncoding::Ascii);
  }

  write_xyz(at("xyz", "gen_xyz3.xyz"), bare);
  write_xyz(at("xyz", "gen_normals6.xyz"), with_normals);
  write_xyz(at("xyz", "gen_colors6.xyz"), with_colors);
  write_xyz(at("xyz", "gen_full9.xyz"), full);
  write_text(at("xyz", "gen_pts7.xyz"), "4\n0 0 0 -100 255 0 0\n1 0 0 12 0 255 0\n0 1 0 7 0 0 255\n0 0 1 0 9 9 9\n");
  write_text(at("xyz", "gen_header.xyz"), "x,y,z\n// comment\n0.5,1e-3,-2\n# c\n1,2,3\n");

  Mesh tetra;
  tetra.vertices = full.positions;
  tetra.faces = tetra_faces();
  write_obj(at("obj", "gen_tetra.obj"), tetra);
  write_text(at("obj", "gen_corners.obj"),
                           "# corner forms and negative indices\nmtllib x.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                           "vt 0 0\nvt 1 1\nvn 0 0 1\ng top\ns off\nf 1/1/1 2/2/1 3/1/1 4/2/1\nf -4//1 -2//1 -1//1\nl 1 2\n");

  Scene scene;
  scene.templates.push_back({"box", "box.obj"});
  scene.templates.push_back({"can", "meshes/can.ply"});
  SceneObject object;
  object.template_name = "box";
  object.pose(0, 3) = 0.25;
  scene.objects.push_back(object);
  object.template_name = "can";
  object.pose.topLeftCorner<3, 3>() *= 2.0;
  scene.objects.push_back(object);
  write_text(at("scene_json", "gen_scene.json"), scene_to_json(scene));

  RecognitionResult result;
  result.method = "infermod";
  result.seconds = 1.5;
  result.cloud = "scan.ply";
  result.templates.push_back({"box", "box.obj", {{"tolerance", 0.01}}});
  FoundObject found;
  found.template_name = "box";
  found.score = 0.75;
  found.mesh = "0_box.ply";
  found.details = {{"found_by", std::string("votes")}, {"patches", std::int64_t{12}}, {"verified", true}};
  result.objects.push_back(found);
  result.summary = {{"objects_found", std::int64_t{1}}};
  result.sections.push_back({"timings_s", {{"recognize", 0.5}, {"surface", 0.25}}});
  write_text(at("result_json", "gen_result.json"), result_to_json(result));

  Annotations annotations;
  annotations.axis = 2;
  annotations.repeat = {4, 5, 6, 7};
  annotations.interchange.push_back({"lids", {{0, 1, 2}, {1, 2, 3}}});
  write_text(at("annotations", "gen_annotations.json"), annotations_to_json(annotations));
  write_text(at("annotations", "gen_empty.json"), "{}");
  write_text(at("annotations", "gen_null_axis.json"), "{\"axis\": null, \"repeat\": [0, 1, 2, 3]}");
  return 0;
}
