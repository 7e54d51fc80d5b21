// `infermod pile --template NAME=PATH ... --count N --out SCENE.json`: a cluttered heap of posed
// template instances on the ground plane, written as SCENE.json (docs/formats.md).
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/scan/pile_scene.h"
#include "infermod/scan/scene_json.h"
#include "terminal_progress.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct PileArgs {
  std::vector<std::string> templates;
  std::string mix, scale_range, out;
  PileOptions options;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string p;
  while (std::getline(ss, p, sep)) parts.push_back(p);
  return parts;
}

double parse_number(const std::string& s, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw Error(what + ": \"" + s + "\" is not a number");
}

int run_pile(PileArgs a) {
  namespace fs = std::filesystem;
  Scene scene;
  std::vector<std::string> names;
  std::vector<Mesh> meshes;
  const fs::path scene_dir = fs::absolute(fs::path(a.out)).parent_path();
  for (const auto& t : a.templates) {
    const auto eq = t.find('=');
    INFERMOD_CHECK(eq != std::string::npos && eq > 0 && eq + 1 < t.size(),
                   "--template " << t << ": expected NAME=PATH (e.g. --template bunny=bunny.obj)");
    const std::string name = t.substr(0, eq), path = t.substr(eq + 1);
    INFERMOD_CHECK(scene.template_index(name) < 0, "--template: the name \"" << name << "\" is given twice");
    try {
      meshes.push_back(read_mesh(path));
    } catch (const Error& e) {
      throw Error("--template " + name + ": " + e.what());
    }
    names.push_back(name);
    scene.templates.push_back({name, fs::absolute(path).lexically_relative(scene_dir).string()});
  }
  if (!a.mix.empty()) {
    std::map<std::string, double> weights;
    for (const auto& part : split(a.mix, ',')) {
      const auto c = part.find(':');
      INFERMOD_CHECK(c != std::string::npos, "--mix " << a.mix << ": expected NAME:WEIGHT,... (e.g. a:3,b:5)");
      const std::string name = part.substr(0, c);
      INFERMOD_CHECK(scene.template_index(name) >= 0, "--mix: \"" << name << "\" is not one of the --template names");
      weights[name] = parse_number(part.substr(c + 1), "--mix " + name);
    }
    for (const auto& n : names) a.options.mix.push_back(weights.count(n) ? weights[n] : 0.0);
  }
  if (!a.scale_range.empty()) {
    const auto p = split(a.scale_range, ',');
    INFERMOD_CHECK(p.size() == 2, "--scale-range " << a.scale_range << ": expected LO,HI (e.g. 0.8,1.2)");
    a.options.scale_min = parse_number(p[0], "--scale-range");
    a.options.scale_max = parse_number(p[1], "--scale-range");
  }
  TerminalProgress progress;
  Stopwatch t;
  const PileResult r = pile_scene(names, meshes, a.options, progress);
  scene.objects = r.objects;
  scene.ground = true;
  scene.ground_z = a.options.ground_z;
  write_scene(a.out, scene);
  std::map<std::string, int> counts;
  for (const auto& o : scene.objects) ++counts[o.template_name];
  std::printf("pile        %9zu objects %7.3f s  (heap radius %g, height %g, cell %g)\n", scene.objects.size(), t.seconds(),
              r.radius, r.height, r.cell);
  for (const auto& n : names) std::printf("  %-24s %d\n", n.c_str(), counts[n]);
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace

Verb add_pile_verb(CLI::App& app) {
  auto a = std::make_shared<PileArgs>();
  auto* sub = app.add_subcommand("pile", "A cluttered heap of posed template instances on a ground plane (SCENE.json)");
  sub->add_option("--template", a->templates, "Template NAME=PATH (.obj or .ply); repeat for each template")->required();
  sub->add_option("--count", a->options.count, "Number of instances")->capture_default_str()->check(CLI::Range(1, 100000));
  sub->add_option("--mix", a->mix, "Relative weights NAME:W,... (weights summing to --count are exact counts; default equal)");
  sub->add_option("--scale-range", a->scale_range, "Uniform scale range LO,HI (default 1,1)");
  sub->add_option("--seed", a->options.seed, "Random seed")->capture_default_str();
  sub->add_option("--cell", a->options.cell_fraction, "Height-map cell, fraction of the mean object diameter")
      ->capture_default_str()->check(CLI::Range(1e-4, 0.5));
  sub->add_option("--spread", a->options.spread, "Radius of the drop disc, times sqrt(sum of squared object radii)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--out", a->out, "Output SCENE.json")->required();
  return {sub, [a]() { return run_pile(*a); }};
}

}  // namespace infermod::cli
