// `infermod tile CLOUD --out DIR [--template PATH ...] [--overlap L] [--tiles N | --max-points M]`:
// cut a cloud too large for one job into overlapping tiles, one cloud file each, and TILES.json
// (docs/tiling.md). Each tile is then an ordinary `infermod reconstruct` job; `infermod merge`
// makes their results one.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/reconstruct/cloud_preparation.h"
#include "infermod/reconstruct/reconstruction.h"
#include "infermod/reconstruct/template_units.h"
#include "infermod/spatial/kd_tree.h"
#include "infermod/tiling/tile_cloud.h"
#include "infermod/tiling/tile_manifest.h"
#include "terminal_progress.h"
#include "verbs.h"

namespace infermod::cli {
namespace {

struct TileArgs {
  std::string cloud, out, units = "auto";
  std::vector<std::string> templates;
  TileCloudOptions options;
};

/// The largest template's diameter in the cloud's units, deciding the units as reconstruct does.
double largest_diameter(const TileArgs& a, const PointCloud& cloud) {
  const double extent = bounding_box(cloud.positions).diagonal();
  double spacing = 0.0;
  if (a.units == "auto") {
    const KdTree tree(cloud.positions);
    const double density = measure_cloud_density(cloud.positions, tree);
    spacing = density > 0.0 ? 1.0 / std::sqrt(density) : 0.0;
  }
  double largest = 0.0;
  for (const std::string& spec : a.templates) {
    const auto eq = spec.find('=');
    const std::string path = eq == std::string::npos || std::filesystem::exists(spec) ? spec : spec.substr(eq + 1);
    const std::string name = std::filesystem::path(path).stem().string();
    const TemplateInput t = read_template(name, path);
    const double d = bounding_box(t.mesh.vertices).diagonal();
    const TemplateUnits u = a.units == "auto" ? template_units_from_size(name, d, extent, spacing) : parse_template_units(a.units);
    largest = std::max(largest, d * u.scale);
  }
  return largest;
}

int run_tile(TileArgs a) {
  namespace fs = std::filesystem;
  INFERMOD_CHECK(a.options.overlap > 0.0 || !a.templates.empty(),
                 "give --overlap LENGTH or the templates (--template PATH), whose largest diameter sets the overlap");
  Stopwatch total;
  const CloudFile file = read_point_cloud(a.cloud);
  const PointCloud& cloud = file.cloud;
  INFERMOD_CHECK(cloud.size() > 0, a.cloud << ": the cloud is empty");
  TileManifest m;
  m.cloud = fs::absolute(a.cloud).string();
  m.points = cloud.size();
  if (a.options.overlap <= 0.0) {
    m.largest_diameter = largest_diameter(a, cloud);
    a.options.overlap = safe_tile_overlap(m.largest_diameter);
  }
  const TiledCloud tiled = tile_cloud(cloud.positions, a.options);
  m.box = tiled.box;
  m.overlap = tiled.overlap;
  fs::create_directories(a.out);
  // PLY cannot record a viewpoint; a single view's tiles keep theirs in PCD.
  const char* ext = cloud.viewpoint ? ".pcd" : ".ply";
  std::printf("read        %9zu points  %7.3f s  (%s)\n", cloud.size(), total.seconds(), a.cloud.c_str());
  std::printf("overlap     %.6g%s\n", m.overlap,
              m.largest_diameter > 0.0 ? (" (1.5 x the largest template diameter " + std::to_string(m.largest_diameter) + ")").c_str() : "");
  std::size_t copies = 0;
  for (std::size_t i = 0; i < tiled.tiles.size(); ++i) {
    const Tile& t = tiled.tiles[i];
    char name[32];
    std::snprintf(name, sizeof name, "tile_%03zu%s", i, ext);
    write_point_cloud((fs::path(a.out) / name).string(), select_points(cloud, t.points));
    m.tiles.push_back({name, t.core, t.bounds, t.points.size(), t.core_points});
    copies += t.points.size();
    std::printf("tile %3zu    %9zu points  (%zu in the core)  core %.4g %.4g %.4g .. %.4g %.4g %.4g\n", i, t.points.size(), t.core_points,
                t.core.min.x(), t.core.min.y(), t.core.min.z(), t.core.max.x(), t.core.max.y(), t.core.max.z());
  }
  const std::string manifest = (fs::path(a.out) / "TILES.json").string();
  write_tile_manifest(manifest, m);
  std::printf("total       %9zu tiles   %7.3f s  (%.2f points written per point) -> %s\n", m.tiles.size(), total.seconds(),
              static_cast<double>(copies) / static_cast<double>(cloud.size()), manifest.c_str());
  return 0;
}

}  // namespace

Verb add_tile_verb(CLI::App& app) {
  auto a = std::make_shared<TileArgs>();
  auto* sub = app.add_subcommand("tile", "Cut a large cloud into overlapping tiles for separate reconstruct jobs (docs/tiling.md)");
  sub->add_option("cloud", a->cloud, "Scene point cloud (.ply .pcd .xyz ...)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "Output folder for tile_NNN.ply and TILES.json")->required();
  sub->add_option("--template", a->templates, "PATH or NAME=PATH of a template of the jobs; the largest sets the overlap");
  sub->add_option("--units", a->units, "Units of the templates, as reconstruct takes them (auto, m, cm, mm, in, ft or a factor)")
      ->capture_default_str();
  sub->add_option("--overlap", a->options.overlap, "Margin around each tile's core (length; default 1.5 x the largest template diameter)");
  sub->add_option("--tiles", a->options.tiles, "Split the fullest tile until there are this many (instead of --max-points)");
  sub->add_option("--max-points", a->options.max_points, "Split every tile whose core holds more points than this")->capture_default_str();
  return {sub, [a]() { return run_tile(*a); }};
}

}  // namespace infermod::cli
