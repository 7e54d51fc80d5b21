// `infermod info FILE`: what a file holds (format, fields, counts, bounds).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "infermod/geometry/bounds.h"
#include "infermod/io/read_file.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct InfoArgs {
  std::string path;
  bool json = false;
};

nlohmann::json describe(const std::string& path, const CloudFile& f) {
  nlohmann::json j;
  j["file"] = path;
  j["format"] = f.info.format;
  j["fields"] = f.info.fields;
  j["points"] = f.cloud.size();
  j["faces"] = f.faces.rows();
  j["normals"] = f.cloud.has_normals();
  j["colors"] = f.cloud.has_colors();
  if (f.info.height > 1) {
    j["organized"] = {{"width", f.info.width}, {"height", f.info.height}};
  }
  // An unorganized cloud drops NaN points too: say so whenever it happened.
  if (f.info.height > 1 || f.info.dropped_invalid > 0) j["dropped_invalid"] = f.info.dropped_invalid;
  if (f.cloud.viewpoint) j["viewpoint"] = {(*f.cloud.viewpoint)[0], (*f.cloud.viewpoint)[1], (*f.cloud.viewpoint)[2]};
  const auto box = bounding_box(f.cloud.positions);
  j["bounds"] = {{"min", {box.min[0], box.min[1], box.min[2]}}, {"max", {box.max[0], box.max[1], box.max[2]}}};
  return j;
}

void print_text(const nlohmann::json& j) {
  std::printf("file:     %s\n", j["file"].get<std::string>().c_str());
  std::printf("format:   %s\n", j["format"].get<std::string>().c_str());
  std::string fields;
  for (const auto& f : j["fields"]) fields += (fields.empty() ? "" : " ") + f.get<std::string>();
  std::printf("fields:   %s\n", fields.c_str());
  std::printf("points:   %zu\n", j["points"].get<std::size_t>());
  if (j["faces"].get<long>() > 0) std::printf("faces:    %ld (triangles)\n", j["faces"].get<long>());
  if (j.contains("organized"))
    std::printf("organized: %zu x %zu, %zu invalid (NaN) points dropped\n", j["organized"]["width"].get<std::size_t>(),
                j["organized"]["height"].get<std::size_t>(), j["dropped_invalid"].get<std::size_t>());
  else if (j.contains("dropped_invalid"))
    std::printf("dropped:  %zu invalid (NaN) points\n", j["dropped_invalid"].get<std::size_t>());
  std::printf("normals:  %s\ncolors:   %s\n", j["normals"].get<bool>() ? "yes" : "no", j["colors"].get<bool>() ? "yes" : "no");
  if (j.contains("viewpoint"))
    std::printf("viewpoint: %g %g %g\n", j["viewpoint"][0].get<double>(), j["viewpoint"][1].get<double>(),
                j["viewpoint"][2].get<double>());
  const auto& mn = j["bounds"]["min"];
  const auto& mx = j["bounds"]["max"];
  std::printf("bounds:   [%g, %g] x [%g, %g] x [%g, %g]\n", mn[0].get<double>(), mx[0].get<double>(), mn[1].get<double>(),
              mx[1].get<double>(), mn[2].get<double>(), mx[2].get<double>());
}

/// Point clouds through read_point_cloud; OBJ meshes as their vertices and faces.
CloudFile read_any(const std::string& path) {
  if (path.size() >= 4 && (path.substr(path.size() - 4) == ".obj" || path.substr(path.size() - 4) == ".OBJ")) {
    Mesh mesh = read_mesh(path);
    CloudFile f;
    f.cloud.positions = std::move(mesh.vertices);
    f.cloud.normals = std::move(mesh.vertex_normals);
    f.faces = std::move(mesh.faces);
    f.info.format = "obj";
    f.info.fields = {"v", f.cloud.has_normals() ? "vn" : "", "f"};
    if (!f.cloud.has_normals()) f.info.fields = {"v", "f"};
    return f;
  }
  return read_point_cloud(path);
}

}  // namespace

Verb add_info_verb(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  auto* sub = app.add_subcommand("info", "Print a point cloud or mesh file's format, fields, counts and bounds");
  sub->add_option("file", args->path, "PLY, PCD, XYZ/PTS/TXT/CSV or OBJ file")->required();
  sub->add_flag("--json", args->json, "Print JSON instead of text");
  return {sub, [args]() {
    const CloudFile f = read_any(args->path);
    const auto j = describe(args->path, f);
    if (args->json)
      std::printf("%s\n", j.dump(2).c_str());
    else
      print_text(j);
    return 0;
  }};
}

}  // namespace infermod::cli
