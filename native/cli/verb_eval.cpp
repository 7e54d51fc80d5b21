// `infermod eval --truth SCENE.json --result RESULT.json [--metric strict|add-s] [--json OUT.json]`:
// recognition and reconstruction metrics against ground truth (docs/formats.md).
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "infermod/base/error.h"
#include "infermod/eval/evaluate_result.h"
#include "infermod/scan/scene_json.h"
#include "terminal_progress.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct EvalArgs {
  std::string truth, result, json, metric = "strict";
  EvaluationOptions options;
};

// "identity", "4 rotations", "continuous about (x, y, z) + 1 flip", "spherical".
std::string describe(const Symmetries& s) {
  if (s.spherical) return "spherical";
  char buf[160];
  if (s.continuous) {
    std::snprintf(buf, sizeof buf, "continuous about (%.3f, %.3f, %.3f)%s", s.axis.x(), s.axis.y(), s.axis.z(),
                  s.discrete.size() > 1 ? " + a flip" : "");
    return buf;
  }
  if (s.discrete.size() <= 1) return "none";
  std::snprintf(buf, sizeof buf, "%zu rotations", s.discrete.size());
  return buf;
}

nlohmann::json symmetry_json(const Symmetries& s) {
  nlohmann::json j = {{"rotations", s.discrete.size()}, {"continuous", s.continuous}, {"spherical", s.spherical},
                      {"axis", {s.axis.x(), s.axis.y(), s.axis.z()}}, {"center", {s.center.x(), s.center.y(), s.center.z()}},
                      {"summary", describe(s)}};
  return j;
}

nlohmann::json topology_json(const MeshTopology& t) {
  return {{"vertices", t.vertices}, {"faces", t.faces}, {"edges", t.edges}, {"boundary_edges", t.boundary_edges},
          {"nonmanifold_edges", t.nonmanifold_edges}, {"misoriented_edges", t.misoriented_edges},
          {"nonmanifold_vertices", t.nonmanifold_vertices}, {"components", t.components},
          {"manifold", t.manifold}, {"watertight", t.watertight}};
}

int run_eval(const EvalArgs& a) {
  Stopwatch t;
  const Scene truth = truth_scene(read_scene(a.truth));  // finds on distractors count as false
  const RecognitionResult result = read_result(a.result);
  TerminalProgress progress;
  EvalArgs args = a;
  args.options.match.metric = parse_pose_metric(a.metric);
  const EvaluationReport r = evaluate_result(truth, scene_base_dir(a.truth), result, scene_base_dir(a.result), args.options, progress);
  const MatchResult& m = r.match;
  std::printf("objects     %zu true, %zu found%s%s\n", truth.objects.size(), result.objects.size(),
              result.method.empty() ? "" : "  by ", result.method.c_str());
  const bool strict = args.options.match.metric == PoseMetric::Strict;
  std::printf("correct     %d (%s < %g x diameter)  precision %.3f  recall %.3f  F1 %.3f\n", m.correct,
              strict ? "ADD over the symmetries" : "closest-point ADD-S", a.options.match.threshold, m.precision,
              m.recall, m.f1);
  std::printf("AR MSSD     %.3f (BOP average recall, thresholds 0.05..0.5 x diameter)\n", m.average_recall);
  if (!m.recall_mspd.empty())
    std::printf("AR MSPD     %.3f (BOP average recall, thresholds 5..50 px x width / 640)\n", m.average_recall_mspd);
  for (const auto& [name, sym] : m.symmetries) std::printf("symmetry    %-20s %s\n", name.c_str(), describe(sym).c_str());
  std::printf("errors      %d wrong template, %d wrong orientation, %d missed; %d duplicates, %d spurious\n",
              m.wrong_template, m.wrong_orientation, m.missed, m.duplicates, m.spurious);
  if (m.correct)
    std::printf("pose error  %.2f deg rotation, %.2f%% of the diameter translation (mean over correct)\n",
                m.mean_rotation_error_deg, 100 * m.mean_translation_error);
  for (const auto& om : r.meshes)
    std::printf("mesh %-3d    %s%s, %zu self-intersections, Chamfer %.2f%%, volume ratio %.3f\n", om.found,
                om.topology.watertight ? "watertight" : "not watertight", om.topology.manifold ? "" : ", non-manifold",
                om.self_intersections, om.chamfer_percent, om.volume_ratio);
  if (r.meshes.size() > 1)
    std::printf("overlap     %g shared volume (%.3f%% of the true volume) in %zu pairs\n", r.interpenetration.total,
                100 * r.interpenetration_fraction, r.interpenetration.pairs.size());
  if (r.scene_surface) {
    const auto& s = *r.scene_surface;
    std::printf("surface     %s%s, %zu components, %zu of %zu objects separated, Chamfer %.2f%% (accuracy %.2f%%, "
                "completeness %.2f%%), coverage %.3f\n",
                s.topology.watertight ? "watertight" : "not watertight", s.topology.manifold ? "" : ", non-manifold",
                s.topology.components, s.objects_separated, s.objects, s.chamfer, s.accuracy, s.completeness, s.coverage);
  }
  std::printf("eval        %7.3f s\n", t.seconds());

  if (!a.json.empty()) {
    nlohmann::json j;
    j["truth"] = a.truth;
    j["result"] = a.result;
    j["method"] = result.method;
    if (result.seconds) j["method_seconds"] = *result.seconds;
    j["threshold"] = a.options.match.threshold;
    j["metric"] = to_string(args.options.match.metric);
    j["average_recall_mssd"] = m.average_recall;
    j["recall_mssd"] = m.recall_mssd;
    if (!m.recall_mspd.empty()) j["average_recall_mspd"] = m.average_recall_mspd, j["recall_mspd"] = m.recall_mspd;
    j["symmetries"] = nlohmann::json::object();
    for (const auto& [name, sym] : m.symmetries) j["symmetries"][name] = symmetry_json(sym);
    j["true_objects"] = truth.objects.size();
    j["found_objects"] = result.objects.size();
    j["correct"] = m.correct;
    j["precision"] = m.precision;
    j["recall"] = m.recall;
    j["f1"] = m.f1;
    j["errors"] = {{"wrong_template", m.wrong_template}, {"wrong_orientation", m.wrong_orientation}, {"missed", m.missed},
                   {"total", m.errors()}};
    j["duplicates"] = m.duplicates;
    j["spurious"] = m.spurious;
    j["mean_rotation_error_deg"] = m.mean_rotation_error_deg;
    j["mean_translation_error"] = m.mean_translation_error;
    j["truth_objects"] = nlohmann::json::array();
    for (std::size_t i = 0; i < m.truth.size(); ++i) {
      const auto& tm = m.truth[i];
      j["truth_objects"].push_back({{"template", truth.objects[i].template_name}, {"outcome", to_string(tm.outcome)},
                                    {"found", tm.found}, {"add_s", tm.add_s}, {"add", tm.add}, {"mssd", tm.mssd}, {"mspd", tm.mspd}, {"rotation_error_deg", tm.rotation_error_deg},
                                    {"translation_error", tm.translation_error}, {"diameter", tm.diameter}});
    }
    j["found"] = nlohmann::json::array();
    for (const auto& fm : m.found) j["found"].push_back({{"outcome", to_string(fm.outcome)}, {"truth", fm.truth}, {"add_s", fm.add_s},
                                                  {"add", fm.add}, {"mssd", fm.mssd}, {"mspd", fm.mspd}});
    j["meshes"] = nlohmann::json::array();
    for (const auto& om : r.meshes)
      j["meshes"].push_back({{"found", om.found}, {"truth", om.truth}, {"topology", topology_json(om.topology)},
                             {"self_intersections", om.self_intersections}, {"chamfer_percent", om.chamfer_percent},
                             {"volume_ratio", om.volume_ratio}});
    j["interpenetration"] = {{"total", r.interpenetration.total}, {"fraction", r.interpenetration_fraction},
                             {"pairs", r.interpenetration.pairs.size()}};
    if (r.scene_surface) {
      const auto& s = *r.scene_surface;
      j["scene_surface"] = {{"topology", topology_json(s.topology)}, {"objects", s.objects},
                            {"objects_separated", s.objects_separated}, {"chamfer_percent", s.chamfer},
                            {"accuracy_percent", s.accuracy}, {"completeness_percent", s.completeness},
                            {"coverage", s.coverage}};
    }
    std::ofstream out(a.json);
    INFERMOD_CHECK(out, "--json " << a.json << ": cannot open the file for writing");
    out << j.dump(1) << "\n";
  }
  return 0;
}

}  // namespace

Verb add_eval_verb(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* sub = app.add_subcommand("eval", "Recognition and reconstruction metrics of RESULT.json against SCENE.json");
  sub->add_option("--truth", a->truth, "Ground truth SCENE.json")->required()->check(CLI::ExistingFile);
  sub->add_option("--result", a->result, "RESULT.json to evaluate")->required()->check(CLI::ExistingFile);
  sub->add_option("--json", a->json, "Write every metric as JSON");
  sub->add_option("--metric", a->metric,
                  "Pose error deciding correct: strict (ADD, minimized over the template's symmetries) or add-s "
                  "(closest-point ADD-S, the lenient metric of the figures before issue 18)")
      ->capture_default_str()->check(CLI::IsMember({"strict", "add-s"}));
  sub->add_option("--threshold", a->options.match.threshold, "Correct when the metric's error < threshold x diameter")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--samples", a->options.chamfer_samples, "Samples per surface for Chamfer distances")
      ->capture_default_str()->check(CLI::Range(10, 10000000));
  sub->add_flag("--no-self-intersections", [a](std::int64_t) { a->options.self_intersections = false; },
                "Skip counting self-intersections of object meshes");
  sub->add_option_function<std::vector<double>>(
         "--camera",
         [a](const std::vector<double>& v) {
           if (v.size() != 5 || !(v[0] > 0 && v[1] > 0 && v[4] >= 1))
             throw CLI::ValidationError("--camera", "takes FX,FY,CX,CY,WIDTH in pixels, with fx, fy > 0 and width >= 1");
           a->options.match.camera = PinholeCamera{v[0], v[1], v[2], v[3], static_cast<int>(v[4])};
         },
         "The depth camera of a one-frame cloud in its own frame, FX,FY,CX,CY,WIDTH: BOP's MSPD and its average recall too")
      ->delimiter(',')
      ->expected(5);
  return {sub, [a]() { return run_eval(*a); }};
}

}  // namespace infermod::cli
