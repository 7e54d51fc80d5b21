// `infermod reconstruct CLOUD --template NAME=PATH ... --out DIR`: recognize the templates in a
// scene cloud and write one closed mesh per object found, with RESULT.json (docs/formats.md).
// The work is one call into the core (reconstruct/reconstruction.h); this file turns arguments
// into options and the result into lines on the terminal.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "infermod/base/error.h"
#include "infermod/priors/prior_cache_location.h"
#include "infermod/reconstruct/option_table.h"
#include "infermod/reconstruct/reconstruction.h"
#include "infermod/reconstruct/result_file.h"
#include "terminal_progress.h"
#include "thread_option.h"
#include "verbs.h"

namespace infermod::cli {
namespace {

struct ReconstructArgs {
  std::string cloud, out, report, priors_cache = "default", preset = "default", options_file, list_format;
  std::vector<std::string> templates, sets, units;
  std::vector<std::pair<std::string, std::string>> user;  // (table key, text) of the user flags given
  bool list_options = false;
  double time_limit = 0.0;
};

/// The command-line spelling of a user option: --max-objects, or --no-solids for a flag that is
/// on by default (build_solids, use_viewpoint).
std::string flag_name(const UserOption& u, const ReconstructOptions& defaults) {
  std::string name = u.name;
  if (option_info(u.key).type == OptionType::Flag && std::get<bool>(get_option(defaults, u.key))) {
    for (const char* prefix : {"build_", "use_"})
      if (name.rfind(prefix, 0) == 0) name = name.substr(std::string(prefix).size());
    name = "no_" + name;
  }
  for (char& c : name) c = c == '_' ? '-' : c;
  return "--" + name;
}

ReconstructOptions options_from(const ReconstructArgs& a) {
  ReconstructOptions o = reconstruct_preset(a.preset);
  if (!a.options_file.empty()) {
    std::ifstream in(a.options_file);
    INFERMOD_CHECK(in, "--options " << a.options_file << ": cannot read the file");
    std::stringstream text;
    text << in.rdbuf();
    apply_options_json(o, text.str(), a.options_file);
  }
  for (const auto& [key, text] : a.user) set_option_text(o, key, text);
  for (const std::string& s : a.sets) {
    const auto eq = s.find('=');
    INFERMOD_CHECK(eq != std::string::npos && eq > 0, "--set " << s << ": expected STAGE.NAME=VALUE");
    set_option_text(o, s.substr(0, eq), s.substr(eq + 1));
  }
  check_options(o);
  return o;
}

std::string shown(const ReconstructOptions& o, const std::string& key) {
  const std::string value = option_text(get_option(o, key));
  return value.empty() ? "none" : value;
}

/// Text for a markdown table cell.
std::string cell(std::string s) {
  for (std::size_t i = s.find('|'); i != std::string::npos; i = s.find('|', i + 2)) s.insert(i, "\\");
  return s;
}

/// Every option with the value of --preset (text), or of every preset (markdown, docs/options.md).
int list_options(const ReconstructArgs& a) {
  INFERMOD_CHECK(a.list_format == "text" || a.list_format == "markdown", "--list-format takes text or markdown, got " << a.list_format);
  if (a.list_format == "text") {
    const ReconstructOptions o = reconstruct_preset(a.preset);
    for (const OptionInfo& info : option_table())
      std::printf("%-36s %-8s %-14s %-18s %s\n", info.key.c_str(), option_type_name(info.type), shown(o, info.key).c_str(),
                  info.range.c_str(), info.doc.c_str());
    return 0;
  }
  std::vector<ReconstructOptions> presets;
  std::string head = "| option | type |", rule = "|---|---|";
  for (const std::string& name : preset_names()) presets.push_back(reconstruct_preset(name)), head += " " + name + " |", rule += "---|";
  std::printf("%s range | meaning |\n%s---|---|\n", head.c_str(), rule.c_str());
  for (const OptionInfo& info : option_table()) {
    std::string row = "| `" + info.key + "` | " + option_type_name(info.type) + " |";
    for (const ReconstructOptions& o : presets) row += " `" + shown(o, info.key) + "` |";
    std::printf("%s %s | %s |\n", row.c_str(), cell(info.range).c_str(), cell(info.doc).c_str());
  }
  return 0;
}

/// NAME=PATH, or PATH alone, named by its file's stem.
std::vector<std::pair<std::string, std::string>> named_templates(const std::vector<std::string>& specs) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || std::filesystem::exists(spec)) {
      const std::string stem = std::filesystem::path(spec).stem().string();
      INFERMOD_CHECK(!stem.empty(), "--template " << spec << ": expected PATH or NAME=PATH");
      out.emplace_back(stem, spec);
      continue;
    }
    INFERMOD_CHECK(eq > 0 && eq + 1 < spec.size(), "--template " << spec << ": expected PATH or NAME=PATH");
    out.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
  }
  return out;
}

/// --units UNIT (every template) or NAME=UNIT (one), later ones winning.
void apply_units(const std::vector<std::string>& specs, std::vector<TemplateInput>& templates) {
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos) {
      for (TemplateInput& t : templates) t.units = spec;
      continue;
    }
    const std::string name = spec.substr(0, eq);
    const auto it = std::find_if(templates.begin(), templates.end(), [&](const TemplateInput& t) { return t.name == name; });
    INFERMOD_CHECK(it != templates.end(), "--units " << spec << ": no template is named " << name);
    it->units = spec.substr(eq + 1);
  }
}

void print_setup(const ReconstructResult& r) {
  const ReconstructStats& s = r.stats;
  if (s.normals_estimated)
    std::printf("normals     estimated     %7.3f s  (oriented %s)\n", r.timings.normals, s.normal_orientation.c_str());
  if (!r.cache_problem.empty()) std::printf("priors      cache not used: %s\n", r.cache_problem.c_str());
  for (const TemplateSummary& t : r.templates)
    std::printf("template    %-16s %5d priors  delta %.4g  %7.3f s%s%s%s\n", t.name.c_str(), t.priors, t.delta, t.analysis_seconds,
                t.priors_reused ? "  (cached)" : "", t.winding_flipped ? "  (faces were wound inward: flipped)" : "",
                t.holes_filled ? ("  (" + std::to_string(t.holes_filled) + " holes closed)").c_str() : "");
  for (const std::string& note : r.notes) std::printf("note        %s\n", note.c_str());
  if (s.noise > 0.0) std::printf("noise       sigma %.4g measured: normals and points smoothed, distance tests widened\n", s.noise);
  for (const TemplateSummary& t : r.templates) {
    std::printf("tolerance   %-16s root %.4f ring %.4f", t.name.c_str(), t.start.root, t.start.ring);
    if (t.calibration_seeds > 0)
      std::printf("  (%d correct of %d seeds on its own scan%s)\n", t.calibration_matches, t.calibration_seeds,
                  t.calibration_cached ? ", cached" : "");
    else
      std::printf("  (not calibrated)\n");
  }
  std::printf("calibration                   %7.3f s\n", r.timings.calibration);
}

void print_run(const ReconstructResult& r) {
  const ReconstructStats& s = r.stats;
  const ReconstructTimings& t = r.timings;
  std::printf("ground      %9zu points\n", s.ground_points);
  std::printf("search      %9zu seeds   %7.3f s  (%zu hypotheses, %zu failed structure, %zu failed verification, %zu repeats skipped, %d tolerance steps: %s)\n",
              s.seeds, t.search, s.hypotheses, s.structure_failures, s.verification_failures, s.repeats, s.tolerance_steps, s.stop_reason.c_str());
  std::printf("structure                     %7.3f s\n", t.structure);
  std::printf("competition                   %7.3f s  (%zu objects half-turned to fit the side the scanner saw)\n", t.challenge, s.turns);
  std::printf("sweep       %9zu objects %7.3f s  (%zu point-pair voting passes over leftover clusters)\n", s.sweep_objects, t.sweep, s.sweep_clusters);
  std::printf("solids      %9zu objects %7.3f s\n", r.objects.size(), t.solids);
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const ReconstructedObject& o = r.objects[i];
    std::printf("object %3zu  %-16s score %.3f  patches %d fitted, %d inferred, %d contradicted%s%s\n", i, o.template_name.c_str(), o.score,
                o.patches_fitted, o.patches_inferred, o.patches_contradicted, o.solid_error.empty() ? "" : "  no solid: ", o.solid_error.c_str());
  }
}

int run_reconstruct(const ReconstructArgs& a) {
  if (a.list_options) return list_options(a);
  INFERMOD_CHECK(!a.cloud.empty(), "give the scene cloud (infermod reconstruct CLOUD --template NAME=PATH --out DIR)");
  INFERMOD_CHECK(!a.templates.empty(), "give at least one --template NAME=PATH");
  INFERMOD_CHECK(!a.out.empty(), "give --out DIR, the folder for the meshes and RESULT.json");
  const ReconstructOptions options = options_from(a);
  TerminalProgress progress;
  Stopwatch total;
  ReconstructionInput input = read_reconstruction_input(a.cloud, named_templates(a.templates));
  apply_units(a.units, input.templates);
  input.priors_cache = resolve_prior_cache(a.priors_cache);
  input.time_limit = a.time_limit;
  std::printf("read        %9zu points  %7.3f s  (%s)\n", input.cloud.size(), total.seconds(), a.cloud.c_str());
  std::printf("priors      cache %s\n", input.priors_cache.empty() ? "none" : input.priors_cache.c_str());
  ReconstructResult r = reconstruct(std::move(input), options, progress);
  print_setup(r);
  print_run(r);
  r.timings.total = total.seconds();
  const std::string report = write_reconstruction(r, a.out, a.report);
  std::printf("total       %9zu objects %7.3f s  -> %s\n", r.objects.size(), total.seconds(), report.c_str());
  if (r.timings.first_run > 0.0)
    std::printf("first run   %7.3f s of template analysis and calibration; with the caches warm this run takes about %.3f s\n", r.timings.first_run,
                r.timings.total - r.timings.first_run);
  return 0;
}

void add_user_flags(CLI::App* sub, const std::shared_ptr<ReconstructArgs>& a) {
  const ReconstructOptions defaults;
  for (const UserOption& u : user_options()) {
    const OptionInfo info = option_info(u.key);
    const std::string name = flag_name(u, defaults);
    if (info.type == OptionType::Flag) {
      const bool on = std::get<bool>(get_option(defaults, u.key));
      sub->add_flag(name, [a, key = u.key, on](std::int64_t) { a->user.emplace_back(key, on ? "false" : "true"); },
                    "Sets " + u.key + " to " + (on ? "false" : "true") + ": " + info.doc);
    } else {
      const std::string shown = option_text(get_option(defaults, u.key));
      const std::string value = info.type == OptionType::Choice ? info.range : info.type == OptionType::Point ? "X,Y,Z"
                                : info.type == OptionType::RealList                                       ? "A,B,..."
                                                                                                          : "VALUE";
      sub->add_option_function<std::string>(name, [a, key = u.key](const std::string& v) { a->user.emplace_back(key, v); },
                                            info.doc + " (" + u.key + (shown.empty() ? "" : ", default " + shown) + ")")
          ->type_name(value);
    }
  }
}

}  // namespace

Verb add_reconstruct_verb(CLI::App& app) {
  auto a = std::make_shared<ReconstructArgs>();
  auto* sub = app.add_subcommand("reconstruct", "Recognize templates in a scene cloud; one closed mesh per object found");
  add_threads_option(sub);
  sub->add_option("cloud", a->cloud, "Scene point cloud (.ply .pcd .xyz ...); normals are estimated when absent")->check(CLI::ExistingFile);
  sub->add_option("--template", a->templates,
                  "PATH or NAME=PATH of a template: a mesh (.obj .ply) or a point cloud of the object (.pcd .ply .xyz ...); repeat for several");
  sub->add_option("--units", a->units,
                  "Units of the templates: auto (from their size), m, cm, mm, in, ft or a factor; NAME=UNIT for one template")
      ->type_name("UNIT");
  sub->add_option("--out", a->out, "Output folder for the meshes and RESULT.json");
  sub->add_option("--report", a->report, "RESULT.json path (default OUT/RESULT.json)");
  sub->add_option("--priors-cache", a->priors_cache,
                  "Prior library file, so templates analyzed before are not analyzed again: default (the per-user cache, "
                  "$XDG_CACHE_HOME/infermod or ~/.cache/infermod), none (no cache), or a path")
      ->capture_default_str();
  std::string presets;
  for (const auto& p : preset_names()) presets += (presets.empty() ? "" : ", ") + p + ": " + preset_description(p);
  sub->add_option("--time-limit", a->time_limit,
                  "Seconds the setup and the search may take (0 = none); at the limit the search stops and the objects found so far "
                  "are kept, their solids built, and a note says so")
      ->type_name("SECONDS");
  sub->add_option("--preset", a->preset, "Starting options: " + presets)->capture_default_str();
  sub->add_option("--options", a->options_file, "JSON file of options: {\"stage\": {\"name\": value}} (after the preset)");
  sub->add_option("--set", a->sets, "STAGE.NAME=VALUE of any option (after --options); repeat for several; see --list-options");
  sub->add_flag_function("--list-options", [a](std::int64_t) { a->list_options = true; },
                         "List every option with its type, default (of --preset), range and meaning, then exit");
  sub->add_option("--list-format", a->list_format, "text, or markdown with every preset (docs/options.md)")->default_val("text")->group("");
  add_user_flags(sub, a);
  return {sub, [a]() { return run_reconstruct(*a); }};
}

}  // namespace infermod::cli
