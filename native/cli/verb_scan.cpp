// `infermod scan SCENE.json --out CLOUD.ply`: a synthetic range scan of a scene with per-point
// ground-truth instance labels (docs/formats.md).
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "infermod/base/error.h"
#include "infermod/io/pcd.h"
#include "infermod/io/read_file.h"
#include "infermod/scan/scene_json.h"
#include "infermod/scan/simulate_scan.h"
#include "terminal_progress.h"
#include "thread_option.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct ScanArgs {
  std::string scene, out, viewpoints, labels, json, normals = "mesh", noise_of = "largest", sensor = "ideal";
  ScanOptions options;
  bool no_ground = false, ascii = false;
};

// Lines "x y z" (look at the scene center) or "x y z tx ty tz"; '#' starts a comment.
void read_viewpoints(const std::string& path, ScanOptions& o) {
  std::ifstream in(path);
  INFERMOD_CHECK(in, "--viewpoints " << path << ": cannot open the file");
  std::string line;
  std::vector<Eigen::Vector3f> eyes, targets;
  bool any_target = false, all_target = true;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ss(line);
    std::vector<float> v;
    float x;
    while (ss >> x) v.push_back(x);
    if (v.empty()) continue;
    INFERMOD_CHECK(v.size() == 3 || v.size() == 6, path << ": line " << n << ": expected \"x y z\" or \"x y z tx ty tz\", got "
                                                      << v.size() << " numbers");
    eyes.emplace_back(v[0], v[1], v[2]);
    if (v.size() == 6) targets.emplace_back(v[3], v[4], v[5]), any_target = true;
    else all_target = false;
  }
  INFERMOD_CHECK(!eyes.empty(), path << ": no viewpoints in the file");
  INFERMOD_CHECK(!any_target || all_target, path << ": give a target on every line or on none");
  o.viewpoints = eyes;
  o.targets = targets;
}

int run_scan(ScanArgs a) {
  if (!a.viewpoints.empty()) read_viewpoints(a.viewpoints, a.options);
  INFERMOD_CHECK(a.normals == "mesh" || a.normals == "estimated", "--normals must be mesh or estimated, got " << a.normals);
  a.options.normals = a.normals == "mesh" ? ScanNormals::Mesh : ScanNormals::Estimated;
  INFERMOD_CHECK(a.noise_of == "largest" || a.noise_of == "own", "--noise-of must be largest or own, got " << a.noise_of);
  a.options.noise_scale = a.noise_of == "largest" ? ScanNoiseScale::Largest : ScanNoiseScale::Own;
  a.options.sensor = default_sensor_model(parse_sensor(a.sensor));
  const bool device = a.options.sensor.kind != Sensor::Ideal;
  Stopwatch t;
  const Scene scene = read_scene(a.scene);
  const auto templates = load_scene_templates(scene, scene_base_dir(a.scene));
  std::vector<Mesh> objects;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) objects.push_back(posed_object_mesh(scene, templates, i));
  a.options.ground = scene.ground && !a.no_ground;
  a.options.ground_z = scene.ground_z;
  TerminalProgress progress;
  const ScanResult r = simulate_scan(objects, a.options, progress);
  const double seconds = t.seconds();
  // One device view to a .pcd keeps its image grid, as a real camera frame would be.
  const bool organized = device && r.images.size() == 1 && a.out.size() > 4 && a.out.substr(a.out.size() - 4) == ".pcd";
  if (organized) {
    const OrganizedView& v = r.images[0];
    write_organized_pcd(a.out, v.positions, v.width, v.height, v.viewpoint, Eigen::Quaternionf(v.rotation),
                        a.ascii ? PcdEncoding::Ascii : PcdEncoding::Binary);
  } else {
    write_point_cloud(a.out, r.cloud, a.ascii);
  }
  if (a.labels.empty()) {
    const auto dot = a.out.find_last_of('.');
    a.labels = (dot == std::string::npos ? a.out : a.out.substr(0, dot)) + ".labels.txt";
  }
  {
    std::FILE* f = std::fopen(a.labels.c_str(), "w");
    INFERMOD_CHECK(f, a.labels << ": cannot open the file for writing");
    std::fprintf(f, "# infermod scan labels of %s: one line per point, \"instance view\" (instance -1 = ground)\n", a.out.c_str());
    for (std::size_t i = 0; i < r.instance.size(); ++i) std::fprintf(f, "%d %d\n", r.instance[i], r.view[i]);
    INFERMOD_CHECK(std::fclose(f) == 0, a.labels << ": writing failed");
  }
  std::size_t ground = 0;
  for (auto i : r.instance) ground += i < 0;
  std::printf("scan        %9zu points  %7.3f s  (%zu views, %zu rays, %zu hits, %zu ground points)\n", r.cloud.size(), seconds,
              r.viewpoints.size(), r.rays, r.hits, ground);
  if (device) {
    const OrganizedView& v = r.images[0];
    std::printf("sensor      %s, %dx%d px, f %.1f px%s\n", a.sensor.c_str(), v.width, v.height, v.focal_px,
                organized ? ", organized (NaN for no return)" : "");
  } else {
    std::printf("noise sigma %g (%s object size, largest %g), keep %g, normals %s\n", r.noise_sigma,
                a.noise_of == "own" ? "each point's own" : "the largest", r.object_size, a.options.keep, a.normals.c_str());
  }
  std::printf("wrote %s and %s\n", a.out.c_str(), a.labels.c_str());
  if (!a.json.empty()) {
    nlohmann::json j;
    j["scene"] = a.scene;
    j["cloud"] = a.out;
    j["labels"] = a.labels;
    j["points"] = r.cloud.size();
    j["ground_points"] = ground;
    j["rays"] = r.rays;
    j["hits"] = r.hits;
    j["seconds"] = seconds;
    j["object_size"] = r.object_size;
    j["noise_sigma"] = r.noise_sigma;
    j["noise_of"] = a.noise_of;
    j["object_sizes"] = r.object_sizes;
    j["keep"] = a.options.keep;
    j["normals"] = a.normals;
    j["sensor"] = a.sensor;
    if (device) {
      j["images"] = nlohmann::json::array();
      for (const auto& v : r.images) {
        const Eigen::Quaternionf q(v.rotation);
        j["images"].push_back({{"width", v.width}, {"height", v.height}, {"focal_px", v.focal_px},
                               {"cx", 0.5 * v.width}, {"cy", 0.5 * v.height},
                               {"viewpoint", {v.viewpoint.x(), v.viewpoint.y(), v.viewpoint.z()}},
                               {"orientation_wxyz", {q.w(), q.x(), q.y(), q.z()}}});
      }
    }
    j["viewpoints"] = nlohmann::json::array();
    for (const auto& v : r.viewpoints) j["viewpoints"].push_back({v.x(), v.y(), v.z()});
    std::ofstream(a.json) << j.dump(1) << "\n";
  }
  return 0;
}

}  // namespace

Verb add_scan_verb(CLI::App& app) {
  auto a = std::make_shared<ScanArgs>();
  auto* sub = app.add_subcommand("scan", "Synthetic range scan of a SCENE.json (first hit, noise, thinning, labels)");
  add_threads_option(sub);
  sub->add_option("scene", a->scene, "SCENE.json")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "Output cloud (.ply .pcd .xyz)")->required();
  auto* views = sub->add_option("--views", a->options.views, "Scanners on a ring around and above the scene")
                    ->capture_default_str()->check(CLI::Range(1, 1000));
  auto* vp = sub->add_option("--viewpoints", a->viewpoints, "File of scanner positions: \"x y z [tx ty tz]\" per line")
                 ->check(CLI::ExistingFile);
  views->excludes(vp);
  sub->add_option("--sensor", a->sensor, "ideal, kinect, realsense or laser (scene in meters; docs/sensor_models.md)")
      ->capture_default_str();
  sub->add_option("--resolution", a->options.resolution, "Rays per view along each image axis (ideal)")->capture_default_str()
      ->check(CLI::Range(1, 16384));
  sub->add_option("--noise", a->options.noise, "Gaussian noise sigma, fraction of an object size (ideal; --noise-of)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--noise-of", a->noise_of, "largest: of the largest object, for every point; own: of the object the "
                  "point lies on (the dissertation's Example 3; ground points: the median object)")->capture_default_str();
  sub->add_option("--keep", a->options.keep, "Fraction of the points kept by random thinning")->capture_default_str()
      ->check(CLI::Range(1e-9, 1.0));
  sub->add_option("--normals", a->normals, "mesh (hit triangle) or estimated (PCA, oriented to the scanner)")->capture_default_str();
  sub->add_option("--elevation", a->options.elevation_degrees, "Ring scanners' elevation in degrees")->capture_default_str();
  sub->add_option("--distance", a->options.distance, "Ring scanners' distance in bounding radii")->capture_default_str();
  sub->add_option("--seed", a->options.seed, "Random seed (noise, thinning)")->capture_default_str();
  sub->add_flag("--no-ground", a->no_ground, "Drop the ground plane's points");
  sub->add_option("--labels", a->labels, "Per-point labels file (default: CLOUD.labels.txt)");
  sub->add_option("--json", a->json, "Write a summary as JSON");
  sub->add_flag("--ascii", a->ascii, "Write ASCII");
  return {sub, [a]() { return run_scan(*a); }};
}

}  // namespace infermod::cli
