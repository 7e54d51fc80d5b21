// `infermod reconstruct CLOUD --template NAME=PATH ... --out DIR`: recognize the templates in a
// scene cloud and write one closed mesh per object found, with RESULT.json (docs/formats.md).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "infermod/cloud/estimate_oriented_normals.h"
#include "infermod/base/error.h"
#include "infermod/io/ply.h"
#include "infermod/io/read_file.h"
#include "infermod/recognize/reconstruct_scene.h"
#include "terminal_progress.h"
#include "verbs.h"

namespace infermod::cli {
namespace {

struct ReconstructArgs {
  std::string cloud, out, report, priors_cache, stats_json, sweep_challenge = "noisy";
  std::vector<std::string> templates;
  TemplateModelOptions model;
  ReconstructOptions options;
  std::string removal = "surface", ground = "auto";
  std::vector<double> scales;
  std::vector<float> viewpoint;
  bool no_solids = false;
  int k = 16;
};

std::vector<double> pose_numbers(const Similarity& t) {
  const Eigen::Matrix4d m = t.matrix();
  std::vector<double> v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.push_back(m(r, c));
  return v;
}

int run_reconstruct(ReconstructArgs& a) {
  TerminalProgress progress;
  Stopwatch total, t;
  CloudFile file = read_point_cloud(a.cloud);
  PointCloud cloud = std::move(file.cloud);
  INFERMOD_CHECK(!cloud.empty(), a.cloud << " holds no points");
  std::printf("read        %9zu points  %7.3f s  (%s)\n", cloud.size(), t.seconds(), file.info.format.c_str());
  if (!a.viewpoint.empty()) cloud.viewpoint = Eigen::Vector3f(a.viewpoint[0], a.viewpoint[1], a.viewpoint[2]);
  double normals_s = 0.0;
  if (!cloud.has_normals()) {
    t = Stopwatch();
    const NormalOrientation how = estimate_oriented_normals(cloud, a.k, progress);
    normals_s = t.seconds();
    std::printf("normals     %9zu points  %7.3f s  (estimated, oriented %s)\n", cloud.size(), normals_s, to_string(how));
  }
  INFERMOD_CHECK(!a.templates.empty(), "give at least one --template NAME=PATH");
  a.options.removal.mode = a.removal == "box" ? RemovalMode::BoundingBox : RemovalMode::Surface;
  a.options.ground = a.ground == "off" ? GroundRemoval::Off : a.ground == "on" ? GroundRemoval::On : GroundRemoval::Auto;
  if (!a.scales.empty()) a.options.hypothesis.scales = a.scales;
  a.options.build_solids = !a.no_solids;
  a.options.sweep_challenge = a.sweep_challenge == "never" ? SweepChallenge::Never
                              : a.sweep_challenge == "always" ? SweepChallenge::Always : SweepChallenge::Noisy;

  PriorLibrary library;
  if (!a.priors_cache.empty()) {
    std::string problem;
    library = PriorLibrary::load_or_empty(a.priors_cache, &problem);
    if (!problem.empty()) std::printf("priors      cache %s not used: %s\n", a.priors_cache.c_str(), problem.c_str());
  }
  double density = 0.0;
  {
    KdTree tree(cloud.positions);
    density = measure_cloud_density(cloud.positions, tree, a.options.seed);
  }
  std::vector<TemplateModel> models;
  std::map<std::string, std::string> paths;
  t = Stopwatch();
  for (const std::string& spec : a.templates) {
    const auto eq = spec.find('=');
    INFERMOD_CHECK(eq != std::string::npos && eq > 0 && eq + 1 < spec.size(), "--template " << spec << ": expected NAME=PATH");
    const std::string name = spec.substr(0, eq), path = spec.substr(eq + 1);
    INFERMOD_CHECK(!paths.count(name), "--template: the name " << name << " is given twice");
    paths[name] = path;
    models.push_back(prepare_template(name, read_mesh(path), a.model, &library, progress, density));
    const TemplateModel& m = models.back();
    std::printf("template    %-16s %5d priors %4zu roots  delta %.4g  %7.3f s%s%s\n", name.c_str(), m.priors.size(), m.root_candidates.size(), m.priors.delta,
                m.analysis_seconds, m.priors_reused ? "  (cached)" : "", m.winding_flipped ? "  (faces were wound inward: flipped)" : "");
    if (m.holes_filled) std::printf("            %-16s %d holes closed\n", "", m.holes_filled);
  }
  const double analysis_s = t.seconds();
  const bool analyzed_any = std::any_of(models.begin(), models.end(), [](const TemplateModel& m) { return !m.priors_reused; });
  if (!a.priors_cache.empty() && analyzed_any) library.save(a.priors_cache);

  // Calibration needs the scene's density and noise; measure them on the cloud.
  t = Stopwatch();
  a.options.noise = scene_noise(cloud, models, a.options);
  if (a.options.noise > 0.0) std::printf("noise       sigma %.4g measured: normals and points smoothed, distance tests widened\n", a.options.noise);
  calibrate_tolerances(models, density, a.options, progress);
  const double calibration_s = t.seconds();
  for (const auto& m : models)
    std::printf("tolerance   %-16s root %.4f ring %.4f  (%d correct of %d seeds on its own scan)\n", m.name.c_str(), m.tol_root,
                m.tol_ring, m.calibration_matches, m.calibration_seeds);
  std::printf("calibration                   %7.3f s\n", calibration_s);

  const ReconstructResult r = reconstruct_scene(cloud, models, a.options, progress);
  std::printf("ground      %9zu points\n", r.stats.ground_points);
  std::printf("search      %9zu seeds   %7.3f s  (%zu hypotheses, %zu failed structure, %zu failed verification, %zu repeats skipped, %d tolerance steps: %s)\n",
              r.stats.seeds, r.timings.search, r.stats.hypotheses, r.stats.structure_failures, r.stats.verification_failures,
              r.stats.repeats, r.stats.tolerance_steps, r.stats.stop_reason.c_str());
  std::printf("structure                     %7.3f s\n", r.timings.structure);
  std::printf("competition                   %7.3f s\n", r.timings.challenge);
  std::printf("sweep       %9zu objects %7.3f s  (%zu point-pair voting passes over leftover clusters)\n", r.stats.sweep_objects,
              r.timings.sweep, r.stats.sweep_clusters);
  std::printf("solids      %9zu objects %7.3f s\n", r.objects.size(), r.timings.solids);

  std::filesystem::create_directories(a.out);
  nlohmann::json j;
  j["method"] = "infermod reconstruct";
  j["cloud"] = a.cloud;
  j["templates"] = nlohmann::json::array();
  for (const auto& m : models)
    j["templates"].push_back({{"name", m.name}, {"path", std::filesystem::absolute(paths[m.name]).string()},
                              {"tol_root", m.tol_root}, {"tol_ring", m.tol_ring}, {"priors", m.priors.size()}});
  j["objects"] = nlohmann::json::array();
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const ReconstructedObject& o = r.objects[i];
    nlohmann::json jo = {{"template", o.template_name}, {"pose", pose_numbers(o.pose)}, {"score", o.score}, {"found_by", o.found_by},
                         {"root_score", o.root_score}, {"ring_score", o.ring_score},
                         {"patches_fitted", o.patches_fitted}, {"patches_inferred", o.patches_inferred},
                         {"patches_contradicted", o.patches_contradicted}, {"points", o.removed_points.size()},
                         {"coverage", o.verification.coverage}, {"purity", o.verification.purity()},
                         {"explained", o.verification.explained}, {"violations", o.verification.violations}, {"mesh", nullptr}};
    if (o.solid) {
      std::ostringstream name;
      name << i << "_" << o.template_name << ".ply";
      PointCloud v;
      v.positions = o.solid->mesh.vertices;
      write_ply((std::filesystem::path(a.out) / name.str()).string(), v, o.solid->mesh.faces, PlyEncoding::BinaryLittleEndian);
      jo["mesh"] = name.str();
      jo["solid_source"] = o.solid->from_template ? "template" : "patches";
    }
    j["objects"].push_back(jo);
    std::printf("object %3zu  %-16s score %.3f  patches %d fitted, %d inferred, %d contradicted\n", i, o.template_name.c_str(),
                o.score, o.patches_fitted, o.patches_inferred, o.patches_contradicted);
  }
  j["leftover_points"] = r.leftover.size();
  j["ground_points"] = r.ground.size();
  j["cloud_density"] = r.cloud_density;
  j["stats"] = {{"seeds", r.stats.seeds}, {"hypotheses", r.stats.hypotheses}, {"structure_failures", r.stats.structure_failures},
                {"verification_failures", r.stats.verification_failures}, {"duplicates", r.stats.duplicates}, {"repeats", r.stats.repeats},
                {"tolerance_steps", r.stats.tolerance_steps}, {"stop_reason", r.stats.stop_reason},
                {"sweep_clusters", r.stats.sweep_clusters}, {"sweep_objects", r.stats.sweep_objects},
                {"recognition_points", r.stats.recognition_points}, {"noise", r.stats.noise}, {"noise_allowed", r.stats.noise_allowed}, {"sparse_normals", r.stats.sparse_normals}, {"viewpoint", r.stats.viewpoint}};
  const double secs = total.seconds();
  j["timings_s"] = {{"normals", normals_s}, {"analysis", analysis_s}, {"calibration", calibration_s},
                    {"prepare", r.timings.prepare}, {"ground", r.timings.ground}, {"search", r.timings.search},
                    {"structure", r.timings.structure}, {"challenge", r.timings.challenge}, {"sweep", r.timings.sweep}, {"solids", r.timings.solids}, {"total", secs}};
  j["seconds"] = secs;
  const std::string report = a.report.empty() ? (std::filesystem::path(a.out) / "RESULT.json").string() : a.report;
  std::ofstream(report) << j.dump(1) << "\n";
  std::printf("total       %9zu objects %7.3f s  -> %s\n", r.objects.size(), secs, report.c_str());
  return 0;
}

}  // namespace

Verb add_reconstruct_verb(CLI::App& app) {
  auto a = std::make_shared<ReconstructArgs>();
  auto* sub = app.add_subcommand("reconstruct", "Recognize templates in a scene cloud; one closed mesh per object found");
  sub->add_option("cloud", a->cloud, "Scene point cloud (.ply .pcd .xyz ...); normals are estimated when absent")->required()->check(CLI::ExistingFile);
  sub->add_option("--template", a->templates, "NAME=PATH of a template mesh (.obj .ply); repeat for several")->required();
  sub->add_option("--out", a->out, "Output folder for the meshes and RESULT.json")->required();
  sub->add_option("--report", a->report, "RESULT.json path (default OUT/RESULT.json)");
  sub->add_option("--priors-cache", a->priors_cache, "Prior library file: templates analyzed before are not analyzed again");
  auto& an = a->model.analysis;
  sub->add_option("--delta", an.delta, "Support radius delta (length; 0 = --delta-fraction x template diagonal)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--delta-fraction", an.delta_fraction, "delta as a fraction of each template's diagonal")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--alpha", an.alpha_degrees, "Support angle alpha (degrees, Eq. 3.1)")->capture_default_str()->check(CLI::Range(1.0, 180.0));
  sub->add_option("--omega", an.omega, "Moment order omega (Eq. 3.3)")->capture_default_str()->check(CLI::Range(1, 8));
  sub->add_option("--priors", an.sample_count, "Priors per template (0 = from the spacing)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--ring", a->options.hypothesis.ring, "Ring size r_max of Eq. 3.9")->capture_default_str()->check(CLI::Range(0, 2));
  sub->add_option("--tol-root", a->options.tol_root, "Starting tol_root (0 = calibrated per template)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--tol-ring", a->options.tol_ring, "Starting tol_ring (0 = calibrated per template)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--kappa", a->options.kappa, "Similarity scale: s = exp(-d / kappa)")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_flag("--no-flips", [a](std::int64_t) { a->options.sign_flips = false; }, "Compare signatures in the canonical frame only (the dissertation)");
  sub->add_option("--scales", a->scales, "Instance scales to search (concentric spheres, Example 13), e.g. --scales 0.8 1 1.25")->delimiter(',');
  sub->add_flag("--estimate-scale", a->options.estimate_scale, "Refine each object's scale");
  sub->add_option("--removal", a->removal, "Point removal: surface (accurate) or box (the dissertation's fast mode)")->capture_default_str()->check(CLI::IsMember({"surface", "box"}));
  sub->add_option("--ground", a->ground, "Remove the dominant plane first: auto, on, off")->capture_default_str()->check(CLI::IsMember({"auto", "on", "off"}));
  sub->add_option("--max-objects", a->options.max_objects, "Stop after this many objects (0 = no limit)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", a->options.seed, "Random seed")->capture_default_str();
  sub->add_option("--k", a->k, "Neighbors for normal estimation when the cloud has none")->capture_default_str()->check(CLI::Range(3, 1000));
  sub->add_flag("--no-solids", a->no_solids, "Skip the MLS solids (poses only)");
  sub->add_option("--min-purity", a->options.min_purity, "Fraction of the points in an object's box it must explain")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--normal-weight", a->options.normal_weight, "Weight of the normal moments in the descriptor (0 = the dissertation's moment signature)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-alignment-search", [a](std::int64_t) { a->options.hypothesis.search_alignments = false; }, "Use Eq. 3.10's single alignment per root match");
  sub->add_option("--coarse-icp", a->options.coarse_icp_iterations, "Whole-template ICP iterations before structure recognition (0 = none)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--coarse-icp-samples", a->options.coarse_icp_samples, "Template samples the whole-template ICP of a patch hypothesis uses")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--challenge", a->options.challenge_seeds, "Seeds for rival templates at each candidate's place (0 = none)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--challenge-pairs", a->options.challenge_point_pairs, "Voted poses per rival template at each candidate's place (0 = none)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--precheck", a->options.precheck_fraction, "Verify the coarse pose before the walk at this fraction of the acceptance tests (0 = no check)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--max-patch-points", a->options.max_patch_points, "Thin a denser cloud on a voxel grid to about this many points per support sphere of the smallest template (0 = use every point)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-polish", [a](std::int64_t) { a->options.polish_steps.clear(); }, "Skip the pose polish (slides along the template's axes that explain more points)");
  sub->add_flag("--solid-mls", [a](std::int64_t) { a->options.solid.surface.project = true; }, "Project the merged sub-samples onto their MLS surface before contouring (Algorithm 4; off by default: they lie on the template's surface already)");
  sub->add_option("--sweep-per-place", a->options.sweep_per_place, "Voted poses per place that go on to the walk in a sweep pass (0 = all)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--sweep-challenge", a->sweep_challenge, "Rival templates compete for the sweep's objects too: never, noisy (when the cloud has position noise) or always")
      ->capture_default_str()->check(CLI::IsMember({"never", "noisy", "always"}));
  sub->add_flag("--no-sweep", [a](std::int64_t) { a->options.sweep = false; }, "Skip the point-pair sweep over leftover clusters after the patch search");
  sub->add_flag("!--rank-by-quality", a->options.rank_noisy_by_coverage,
                "In a noisy cloud, rank rival candidates by verification quality alone (default: quality times coverage)");
  sub->add_flag("--no-sweep-pool", [a](std::int64_t) { a->options.sweep_pool = false; },
                "Skip the sweep's last pass, which votes over all leftover points at once (for objects an occluder split into pieces)");
  sub->add_flag("--dissertation", [a](std::int64_t) {
    a->options.normal_weight = 0.0, a->options.sign_flips = false, a->options.hypothesis.search_alignments = false;
    a->options.coarse_icp_iterations = 0, a->options.challenge_seeds = 0, a->options.ground = GroundRemoval::Off;
    a->options.sweep = false, a->options.polish_steps.clear(), a->options.precheck_fraction = 0.0;
    a->options.challenge_point_pairs = 0, a->options.tolerance_floor = 0.5, a->options.max_patch_points = 0.0;
    a->options.min_purity = 0.0, a->options.removal.mode = RemovalMode::BoundingBox, a->options.repeat_distance_fraction = 0.0;
    a->options.solid.surface.project = true, a->options.solid.thin_fraction = 0.1, a->options.noise = 0.0;
    a->options.sparse_normal_points = 0.0, a->options.use_viewpoint = false;
  }, "The dissertation's choices everywhere it made one: no noise allowance, the given normals on sparse clouds, no use of the viewpoint, moment signatures only, no sign flips, one alignment, no whole-template ICP before the walk, no competition, no point-pair sweep, no pose polish, no check of the coarse pose before the walk, every hypothesis tried (also repeats of failed ones), MLS projection of the solids' samples, tolerances down to 50%, every point of the cloud, no ground removal, no purity test, box removal (tolerances stay calibrated: the dissertation set them by hand)");
  sub->add_option("--min-patch-points", a->model.min_patch_points, "Grow delta until a fully seen patch holds this many cloud points (0 = keep delta)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--min-support", a->options.min_object_support, "Pose support a coarse pose needs before structure recognition")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--node-quantile", a->options.node_quantile, "Calibration quantile of the node match threshold")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--tolerance-floor", a->options.tolerance_floor, "Stop when tolerances fall below this fraction of their start")->capture_default_str()->check(CLI::Range(0.01, 1.0));
  sub->add_option("--max-contradiction", a->options.structure.max_contradiction_fraction, "Fail an object when more of its data-backed patches contradict the template")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  sub->add_option("--noise", a->options.noise, "Sigma of the cloud's position noise (length; < 0 = measured on the cloud, 0 = none): "
                  "distance tests widen to 2.5 sigma, normals are re-estimated over 3 sigma")->capture_default_str();
  sub->add_option("--viewpoint", a->viewpoint, "Position X,Y,Z of the scanner, for a cloud from one view (a PCD file's VIEWPOINT is read): "
                  "candidates are judged by what it could have seen of them")->delimiter(',')->expected(3);
  sub->add_option("--empty-gap-cells", a->options.visibility.empty_gap_cells,
                  "With a viewpoint: a direction with no observation in this many map cells around it counts as looked "
                  "through (-1 = unknown; for a sensor with holes on dark or shiny surfaces)")
      ->capture_default_str()->check(CLI::Range(-1, 100));
  sub->add_flag("!--no-viewpoint", a->options.use_viewpoint, "Ignore the viewpoint (verification by the whole template, as for several views)");
  sub->add_option("--sparse-normals", a->options.sparse_normal_points, "Re-estimate the normals (adaptive neighborhoods) of a cloud with fewer points than this "
                  "per disc of the smallest delta (0 = never)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--min-coverage", a->options.min_coverage, "Fraction of a template's surface the cloud must support")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  return {sub, [a]() {
            a->model.analysis.seed = a->options.seed;
            return run_reconstruct(*a);
          }};
}

}  // namespace infermod::cli
