// `infermod analyze TEMPLATE --out PRIORS.bin`: the template analysis of Algorithm 1 (samples,
// patches, signatures, weights, neighbor graph), saved as a prior library.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"
#include "infermod/priors/prior_library.h"
#include "terminal_progress.h"
#include "thread_option.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct AnalyzeArgs {
  std::string in, out, json, name;
  TemplateAnalysisOptions options;
};

nlohmann::json weight_stats(const Eigen::VectorXd& w) {
  if (w.size() == 0) return {{"min", 0}, {"max", 0}, {"mean", 0}, {"median", 0}};
  std::vector<double> v(w.data(), w.data() + w.size());
  std::sort(v.begin(), v.end());
  return {{"min", v.front()}, {"max", v.back()}, {"mean", w.mean()}, {"median", v[v.size() / 2]}};
}

nlohmann::json stats(const AnalyzeArgs& a, const Mesh& mesh, const TemplatePriors& p) {
  nlohmann::json j;
  j["template"] = a.in;
  j["name"] = a.name;
  j["out"] = a.out;
  j["vertices"] = mesh.vertex_count();
  j["faces"] = mesh.face_count();
  j["diagonal"] = p.diagonal;
  j["area"] = p.area;
  j["delta"] = p.delta;
  j["delta_clamped"] = p.delta_clamped;
  const auto& o = p.options;
  j["parameters"] = {{"alpha", o.alpha_degrees}, {"omega", o.omega}, {"samples", o.sample_count},
                     {"subsamples", o.subsample_count}, {"seed", o.seed}, {"feature_angle", o.feature_angle_degrees},
                     {"occlusion_rays", o.occlusion_rays}, {"max_ring", o.max_ring}};
  std::size_t ring1 = 0, ring2 = 0;
  for (auto d : p.graph.ring_distance) (d == 1 ? ring1 : ring2) += 1;
  j["counts"] = {{"samples", p.size()}, {"subsamples", p.subsamples.rows()}, {"patch_faces", p.patch_faces.size()},
                 {"signature_length", p.signatures.cols()}, {"graph_edges", p.graph.edge_count()},
                 {"graph_components", connected_components(p.graph)}, {"ring1_entries", ring1}, {"ring2_entries", ring2}};
  const auto& t = p.timings;
  j["timings_s"] = {{"prepare", t.prepare}, {"sampling", t.sampling}, {"patches", t.patches},
                    {"subsampling", t.subsampling}, {"signatures", t.signatures}, {"features", t.features},
                    {"occlusion", t.occlusion}, {"graph", t.graph}, {"total", t.total}};
  j["feature_weight"] = weight_stats(p.feature_weights);
  j["occlusion_weight"] = weight_stats(p.occlusion_weights);
  return j;
}

int run_analyze(AnalyzeArgs& a) {
  Stopwatch read_time;
  const Mesh mesh = read_mesh(a.in);
  const double t_read = read_time.seconds();
  if (a.name.empty()) a.name = std::filesystem::path(a.in).stem().string();
  TemplatePriors priors;
  {
    TerminalProgress progress;
    priors = analyze_template(mesh.vertices, mesh.faces, a.options, progress);
  }
  // Add to an existing library at --out when it is valid; a bad one is replaced, not trusted.
  std::string problem;
  PriorLibrary lib = std::filesystem::exists(a.out) ? PriorLibrary::load_or_empty(a.out, &problem) : PriorLibrary{};
  if (!problem.empty()) std::fprintf(stderr, "infermod: replacing unreadable prior library: %s\n", problem.c_str());
  lib.add(a.name, template_key(mesh.vertices, mesh.faces, a.options), priors);
  lib.save(a.out);

  const auto& t = priors.timings;
  std::printf("template  %s: %zu vertices, %zu faces (read %.3f s)\n", a.in.c_str(), mesh.vertex_count(), mesh.face_count(), t_read);
  std::printf("delta     %g (%s)%s\n", priors.delta, a.options.delta > 0 ? "given" : "fraction of the diagonal",
              priors.delta_clamped ? ", clamped to the diagonal" : "");
  std::printf("priors    %d samples, %ld sub-samples, %d graph edges, %d component(s)\n", priors.size(),
              static_cast<long>(priors.subsamples.rows()), priors.graph.edge_count(), connected_components(priors.graph));
  std::printf("weights   feature mean %.3f, occlusion mean %.3f\n", priors.feature_weights.mean(), priors.occlusion_weights.mean());
  std::printf("time      %.3f s: sampling %.3f, patches %.3f, sub-sampling %.3f, signatures %.3f, features %.3f, occlusion %.3f, graph %.3f\n",
              t.total, t.sampling, t.patches, t.subsampling, t.signatures, t.features, t.occlusion, t.graph);
  std::printf("wrote     %s (template '%s')\n", a.out.c_str(), a.name.c_str());
  if (!a.json.empty()) {
    std::ofstream f(a.json);
    INFERMOD_CHECK(f.good(), "cannot write " << a.json);
    f << stats(a, mesh, priors).dump(2) << "\n";
    INFERMOD_CHECK(!f.fail(), "failed writing " << a.json);
  }
  return 0;
}

}  // namespace

Verb add_analyze_verb(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  auto& o = args->options;
  auto* sub = app.add_subcommand("analyze", "Analyze a template mesh into priors (samples, patches, signatures, weights, graph)");
  add_threads_option(sub);
  sub->add_option("template", args->in, "Template mesh (.ply or .obj)")->required();
  sub->add_option("--out", args->out, "Prior library to write (added to it when it exists)")->required();
  sub->add_option("--json", args->json, "Also write counts, timings and weight statistics as JSON");
  sub->add_option("--name", args->name, "Name of the template in the library (default: the file's stem)");
  sub->add_option("--delta", o.delta, "Support radius (length); default: --delta-fraction of the diagonal");
  sub->add_option("--delta-fraction", o.delta_fraction, "Support radius as a fraction of the bounding-box diagonal")->capture_default_str();
  sub->add_option("--alpha", o.alpha_degrees, "Support angle in degrees (Eq. 3.1)")->capture_default_str();
  sub->add_option("--omega", o.omega, "Moment order (Eq. 3.3)")->capture_default_str();
  sub->add_option("--samples", o.sample_count, "Number of priors; 0 = from --spacing")->capture_default_str();
  sub->add_option("--spacing", o.sample_spacing, "Sample spacing (length) when --samples is 0; default: delta");
  sub->add_option("--subsamples", o.subsample_count, "Sub-samples per patch")->capture_default_str();
  sub->add_option("--feature-angle", o.feature_angle_degrees, "Dihedral angle of feature edges, degrees (Eq. 3.5)")->capture_default_str();
  sub->add_option("--occlusion-rays", o.occlusion_rays, "Hammersley rays per sample (Eq. 3.6)")->capture_default_str();
  sub->add_option("--max-ring", o.max_ring, "Ring sizes stored in the graph")->capture_default_str();
  sub->add_option("--seed", o.seed, "Random seed")->capture_default_str();
  return {sub, [args]() { return run_analyze(*args); }};
}

}  // namespace infermod::cli
