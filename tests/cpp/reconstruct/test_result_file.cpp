// RESULT.json and the solids as write_reconstruction writes them (reconstruct/result_file.h),
// read back by eval's read_result: a run filled in by hand comes back as it was put in.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <variant>

#include "../scan/shapes.h"
#include "../test_helpers.h"
#include "infermod/eval/result_json.h"
#include "infermod/io/read_file.h"
#include "infermod/reconstruct/result_file.h"

namespace infermod {
namespace {

namespace fs = std::filesystem;

/// Two objects (a box with its solid, a can whose solid failed), their two templates, and
/// counts, times and options that no default has.
ReconstructResult hand_made_result() {
  ReconstructResult r;
  ReconstructedObject box;
  box.model = 0;
  box.template_name = "box";
  box.found_by = "patches";
  box.pose.scale = 1.25;
  box.pose.rotation = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  box.pose.translation = Eigen::Vector3d(0.3, -0.2, 0.15);
  box.score = 0.8125;
  box.root_score = 0.625;
  box.ring_score = 0.75;
  box.patches_fitted = 12;
  box.patches_inferred = 3;
  box.patches_contradicted = 1;
  box.verification.explained = 500;
  box.verification.in_box = 520;
  box.verification.violations = 2;
  box.verification.coverage = 0.4;
  box.fit_rms = 0.0012;
  box.removed_points = {4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
  ObjectSolid solid;
  solid.mesh = test::box_mesh(Eigen::Vector3f(0.1f, 0.2f, 0.3f), Eigen::Vector3f(0.4f, 0.5f, 0.7f));
  box.solid = solid;
  r.objects.push_back(box);

  ReconstructedObject can;
  can.model = 1;
  can.template_name = "can";
  can.found_by = "point pairs";
  can.pose.translation = Eigen::Vector3d(-0.5, 0.25, 0.0);
  can.score = 0.5;
  can.patches_fitted = 4;
  can.solid_error = "too few samples for a surface";
  r.objects.push_back(can);

  TemplateSummary t;
  t.name = "box";
  t.source = "meshes/box.obj";
  t.start = {0.3, 0.4};
  t.calibrated_tol_root = 0.31;
  t.calibrated_tol_ring = 0.41;
  t.calibration_seeds = 20;
  t.calibration_matches = 12;
  t.priors = 150;
  t.delta = 0.0125;
  t.diameter = 0.25;
  t.symmetries.discrete.assign(4, Eigen::Matrix3d::Identity());  // a box's four (the values do not matter here)
  r.templates.push_back(t);
  t.name = "can";
  t.source = "meshes/can.ply";
  t.priors = 90;
  t.symmetries.discrete.resize(2);
  t.symmetries.continuous = true;
  r.templates.push_back(t);

  r.leftover = {1, 2, 3};
  r.ground = {20, 21, 22, 23, 24};
  r.cloud_density = 25000.0;
  r.cloud_source = "scan.ply";
  r.preset = "dissertation";
  r.changed_options = {{"search.ring", "1"}, {"remove.mode", "surface"}};
  r.stats.seeds = 40;
  r.stats.hypotheses = 9;
  r.stats.repeats = 2;
  r.stats.tolerance_steps = 3;
  r.stats.final_tolerance_factor = 0.857375;
  r.stats.noise = 0.001;
  r.stats.viewpoint = true;
  r.stats.normal_orientation = "viewpoint";
  r.stats.stop_reason = "no seeds left";
  r.timings.search = 0.75;
  r.timings.total = 1.5;
  return r;
}

template <typename T>
void expect_field(const ResultFields& fields, const std::string& name, const T& value) {
  const ResultValue* v = find_field(fields, name);
  ASSERT_NE(v, nullptr) << name;
  ASSERT_TRUE(std::holds_alternative<T>(*v)) << name << " holds another type";
  EXPECT_EQ(std::get<T>(*v), value) << name;
}

const ResultFields& section(const RecognitionResult& r, const std::string& name) {
  for (const auto& [n, fields] : r.sections)
    if (n == name) return fields;
  ADD_FAILURE() << "no section " << name;
  static const ResultFields none;
  return none;
}

TEST(ResultFile, WrittenRunReadsBackAsItWasFilledIn) {
  const ReconstructResult r = hand_made_result();
  const fs::path folder = fs::path(test::temp_path("run")) / "out";
  fs::remove_all(folder);
  const std::string path = write_reconstruction(r, folder.string());
  EXPECT_EQ(fs::path(path), folder / "RESULT.json");

  std::ifstream in(path);
  const nlohmann::json raw = nlohmann::json::parse(in);
  EXPECT_EQ(raw.at("format"), "infermod-result");
  EXPECT_EQ(raw.at("version"), 1);

  const RecognitionResult back = read_result(path);
  EXPECT_EQ(back.method, "infermod reconstruct");
  EXPECT_EQ(back.cloud, "scan.ply");
  ASSERT_TRUE(back.seconds.has_value());
  EXPECT_EQ(*back.seconds, 1.5);

  ASSERT_EQ(back.templates.size(), 2u);
  EXPECT_EQ(back.templates[0].name, "box");
  EXPECT_EQ(back.templates[0].path, "meshes/box.obj");
  EXPECT_EQ(back.templates[1].name, "can");
  EXPECT_EQ(back.templates[1].path, "meshes/can.ply");
  expect_field(back.templates[0].details, "tol_root", 0.3);
  expect_field(back.templates[0].details, "calibrated_tol_ring", 0.41);
  expect_field(back.templates[0].details, "calibration_matches", std::int64_t{12});
  expect_field(back.templates[1].details, "priors", std::int64_t{90});
  expect_field(back.templates[0].details, "symmetry", std::string("4 rotations"));
  expect_field(back.templates[0].details, "symmetry_rotations", std::int64_t{4});
  expect_field(back.templates[1].details, "symmetry", std::string("continuous + flip"));

  ASSERT_EQ(back.objects.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.objects[i].template_name, r.objects[i].template_name);
    EXPECT_EQ(back.objects[i].pose, r.objects[i].pose.matrix()) << "object " << i;
    ASSERT_TRUE(back.objects[i].score.has_value());
    EXPECT_EQ(*back.objects[i].score, r.objects[i].score);
  }
  EXPECT_EQ(back.objects[0].mesh, "0_box.ply");
  EXPECT_EQ(back.objects[1].mesh, "") << "the can has no solid";
  const Mesh solid = read_mesh((folder / back.objects[0].mesh).string());
  EXPECT_EQ(solid.vertices.rows(), r.objects[0].solid->mesh.vertices.rows());
  EXPECT_EQ(solid.faces.rows(), r.objects[0].solid->mesh.faces.rows());
  EXPECT_EQ(solid.vertices, r.objects[0].solid->mesh.vertices);
  EXPECT_FALSE(fs::exists(folder / "1_can.ply"));

  const ResultFields& box = back.objects[0].details;
  expect_field(box, "found_by", std::string("patches"));
  expect_field(box, "patches_fitted", std::int64_t{12});
  expect_field(box, "patches_inferred", std::int64_t{3});
  expect_field(box, "patches_contradicted", std::int64_t{1});
  expect_field(box, "points", std::int64_t{10});
  expect_field(box, "explained", std::int64_t{500});
  expect_field(box, "violations", std::int64_t{2});
  expect_field(box, "coverage", 0.4);
  expect_field(box, "fit_rms", 0.0012);
  expect_field(box, "supported_share", 0.4);  // no viewpoint: the whole surface's coverage
  expect_field(box, "turned", false);
  expect_field(box, "purity", 500.0 / 520.0);
  expect_field(box, "solid_source", std::string("patches"));
  EXPECT_EQ(find_field(box, "solid_error"), nullptr);
  const ResultFields& can = back.objects[1].details;
  expect_field(can, "found_by", std::string("point pairs"));
  expect_field(can, "patches_fitted", std::int64_t{4});
  expect_field(can, "solid_error", std::string("too few samples for a surface"));
  EXPECT_EQ(find_field(can, "solid_source"), nullptr);

  expect_field(back.summary, "leftover_points", std::int64_t{3});
  expect_field(back.summary, "ground_points", std::int64_t{5});
  expect_field(back.summary, "cloud_density", 25000.0);

  const ResultFields& stats = section(back, "stats");
  expect_field(stats, "seeds", std::int64_t{40});
  expect_field(stats, "hypotheses", std::int64_t{9});
  expect_field(stats, "repeats", std::int64_t{2});
  expect_field(stats, "tolerance_steps", std::int64_t{3});
  expect_field(stats, "final_tolerance_factor", 0.857375);
  expect_field(stats, "noise", 0.001);
  expect_field(stats, "viewpoint", true);
  expect_field(stats, "normal_orientation", std::string("viewpoint"));
  expect_field(stats, "stop_reason", std::string("no seeds left"));
  const ResultFields& timings = section(back, "timings_s");
  expect_field(timings, "search", 0.75);
  expect_field(timings, "total", 1.5);
  const ResultFields& options = section(back, "options");
  expect_field(options, "preset", std::string("dissertation"));
  expect_field(options, "search.ring", std::string("1"));
  expect_field(options, "remove.mode", std::string("surface"));
  EXPECT_EQ(options.size(), 3u);
}

TEST(ResultFile, MeshPathsAreRelativeToTheReportsFolder) {
  const ReconstructResult r = hand_made_result();
  const fs::path root = test::temp_path("elsewhere");
  fs::remove_all(root);
  fs::create_directories(root / "reports");
  const std::string report = (root / "reports" / "run.json").string();
  EXPECT_EQ(write_reconstruction(r, (root / "meshes").string(), report), report);
  EXPECT_FALSE(fs::exists(root / "meshes" / "RESULT.json"));
  const RecognitionResult back = read_result(report);
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[0].mesh, "../meshes/0_box.ply");
  EXPECT_TRUE(fs::exists(root / "reports" / back.objects[0].mesh));
  EXPECT_EQ(read_mesh((root / "reports" / back.objects[0].mesh).string()).vertices.rows(), 8);
}

TEST(ResultFile, ContentsNameEachObjectsSolidFile) {
  const ReconstructResult r = hand_made_result();
  EXPECT_EQ(solid_file_name(0, r.objects[0]), "0_box.ply");
  EXPECT_EQ(solid_file_name(7, r.objects[1]), "7_can.ply");
  // Objects past the given names have no mesh.
  const RecognitionResult c = result_file_contents(r, {"x/0_box.ply"});
  ASSERT_EQ(c.objects.size(), 2u);
  EXPECT_EQ(c.objects[0].mesh, "x/0_box.ply");
  EXPECT_EQ(c.objects[1].mesh, "");
}

TEST(ResultFile, ParseRejectsAnotherFormatAndANewerVersion) {
  const auto parse_error = [](const std::string& text) {
    return test::error_message([&] { parse_result_json(text, "run.json"); });
  };
  const std::string format = parse_error(R"({"format": "other-result", "version": 1, "objects": []})");
  EXPECT_TRUE(test::mentions(format, "run.json"));
  EXPECT_TRUE(test::mentions(format, "format"));
  EXPECT_TRUE(test::mentions(format, "infermod-result"));
  const std::string version = parse_error(R"({"format": "infermod-result", "version": 2, "objects": []})");
  EXPECT_TRUE(test::mentions(version, "run.json"));
  EXPECT_TRUE(test::mentions(version, "version 2"));
  EXPECT_TRUE(
      test::mentions(parse_error(R"({"format": "infermod-result", "version": 0, "objects": []})"), "version 0"));
  EXPECT_EQ(parse_error(R"({"format": "infermod-result", "version": 1, "objects": []})"), "");
}

}  // namespace
}  // namespace infermod
