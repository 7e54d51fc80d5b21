// `infermod merge TILES.json RESULT.json ... --out DIR`: the results of the tile jobs made one
// RESULT.json, with the kept objects' solids copied beside it (docs/tiling.md). Each result is
// matched to its tile by the cloud it names; the rule is merge_results.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "infermod/base/error.h"
#include "infermod/reconstruct/reconstruction.h"
#include "infermod/tiling/merge_results.h"
#include "infermod/tiling/tile_manifest.h"
#include "terminal_progress.h"
#include "verbs.h"

namespace infermod::cli {
namespace {

namespace fs = std::filesystem;

struct MergeArgs {
  std::string manifest, out, report;
  std::vector<std::string> results;
};

fs::path same_file_key(const fs::path& p) { return fs::weakly_canonical(fs::absolute(p)); }

/// A result file's path for a file it names (relative paths are relative to its folder).
fs::path beside(const std::string& result, const std::string& named) {
  const fs::path p(named);
  return p.is_absolute() ? p : fs::absolute(result).parent_path() / p;
}

int run_merge(const MergeArgs& a) {
  Stopwatch total;
  const TileManifest m = read_tile_manifest(a.manifest);
  const fs::path manifest_dir = fs::absolute(a.manifest).parent_path();
  std::map<fs::path, std::size_t> tile_of;
  for (std::size_t i = 0; i < m.tiles.size(); ++i) tile_of[same_file_key(manifest_dir / m.tiles[i].cloud)] = i;

  std::vector<std::vector<FoundObject>> finds(m.tiles.size());
  std::vector<std::string> result_path(m.tiles.size());
  std::vector<RecognitionResult> results(m.tiles.size());
  std::map<std::string, TemplateExtent> extents;
  std::map<std::string, fs::path> template_file;
  double seconds = 0.0, slowest = 0.0;
  for (const std::string& path : a.results) {
    RecognitionResult r = read_result(path);
    INFERMOD_CHECK(!r.cloud.empty(), path << " does not name the cloud it was run on, so it cannot be matched to a tile");
    const auto it = tile_of.find(same_file_key(r.cloud));
    INFERMOD_CHECK(it != tile_of.end(), path << " was run on " << r.cloud << ", which is none of the tiles of " << a.manifest);
    const std::size_t t = it->second;
    INFERMOD_CHECK(result_path[t].empty(), "tile " << m.tiles[t].cloud << " has two results: " << result_path[t] << " and " << path);
    for (const ResultTemplate& rt : r.templates) {
      if (extents.count(rt.name) || rt.path.empty()) continue;
      const fs::path file = beside(path, rt.path);
      const AxisAlignedBox b = bounding_box(read_template(rt.name, file.string()).mesh.vertices);
      extents[rt.name] = {((b.min + b.max) / 2).cast<double>(), static_cast<double>(b.diagonal())};
      template_file[rt.name] = fs::absolute(file);
    }
    seconds += r.seconds.value_or(0.0), slowest = std::max(slowest, r.seconds.value_or(0.0));
    finds[t] = r.objects;
    result_path[t] = path;
    results[t] = std::move(r);
  }
  for (std::size_t t = 0; t < m.tiles.size(); ++t)
    INFERMOD_CHECK(!result_path[t].empty(), "tile " << m.tiles[t].cloud << " has no result among the " << a.results.size()
                                                    << " given: run its job, or pass its RESULT.json");

  std::vector<AxisAlignedBox> cores;
  for (const TileEntry& t : m.tiles) cores.push_back(t.core);
  const MergedResults merged = merge_results(m.box, cores, finds, extents);

  fs::create_directories(a.out);
  const fs::path report = a.report.empty() ? fs::path(a.out) / "RESULT.json" : fs::path(a.report);
  const fs::path report_dir = fs::absolute(report).parent_path();
  fs::create_directories(report_dir);
  RecognitionResult out;
  out.method = "infermod merge";
  out.cloud = m.cloud;
  out.seconds = seconds;  // the jobs' serial sum; tile_seconds_max is the wall time with one machine per tile
  for (const auto& [name, file] : template_file) out.templates.push_back({name, fs::proximate(file, report_dir).generic_string(), {}});
  std::size_t count = 0;
  for (const MergedFind& k : merged.kept) {
    FoundObject o = finds[static_cast<std::size_t>(k.tile)][static_cast<std::size_t>(k.object)];
    if (!o.mesh.empty()) {
      const fs::path from = beside(result_path[static_cast<std::size_t>(k.tile)], o.mesh);
      const fs::path to = fs::path(a.out) / (std::to_string(out.objects.size()) + "_" + o.template_name + ".ply");
      fs::copy_file(from, to, fs::copy_options::overwrite_existing);
      o.mesh = fs::proximate(fs::absolute(to), report_dir).generic_string();
    }
    o.details.emplace_back("tile", static_cast<std::int64_t>(k.tile));
    out.objects.push_back(std::move(o));
    ++count;
  }
  std::size_t found = 0;
  for (const auto& f : finds) found += f.size();
  out.summary = {{"tiles", static_cast<std::int64_t>(m.tiles.size())},
                 {"tile_finds", static_cast<std::int64_t>(found)},
                 {"outside_core", static_cast<std::int64_t>(merged.outside_core)},
                 {"duplicates", static_cast<std::int64_t>(merged.duplicates)},
                 {"tile_seconds_max", slowest}};
  write_result(report.string(), out);
  std::printf("tiles       %9zu results, %zu finds\n", m.tiles.size(), found);
  std::printf("dropped     %9zu finds centered in another tile's core, %zu duplicates\n", merged.outside_core, merged.duplicates);
  std::printf("total       %9zu objects %7.3f s  -> %s\n", count, total.seconds(), report.string().c_str());
  return 0;
}

}  // namespace

Verb add_merge_verb(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  auto* sub = app.add_subcommand("merge", "Make the RESULT.json files of tile jobs one result (docs/tiling.md)");
  sub->add_option("manifest", a->manifest, "TILES.json written by infermod tile")->required()->check(CLI::ExistingFile);
  sub->add_option("results", a->results, "RESULT.json of every tile's reconstruct job")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "Output folder for RESULT.json and the kept objects' meshes")->required();
  sub->add_option("--report", a->report, "RESULT.json path (default OUT/RESULT.json)");
  return {sub, [a]() { return run_merge(*a); }};
}

}  // namespace infermod::cli
