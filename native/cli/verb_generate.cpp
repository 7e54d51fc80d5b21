// `infermod generate --template T --curve C.json|--hilbert K|--turtle N|--random-walk N --out M.ply`:
// a new closed mesh from an annotated template along a curve (Ch. IV, Algorithm 5).
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "infermod/base/error.h"
#include "infermod/generate/generate_object.h"
#include "infermod/io/obj.h"
#include "infermod/io/ply.h"
#include "infermod/io/read_file.h"
#include "terminal_progress.h"
#include "thread_option.h"
#include "verbs.h"

namespace infermod::cli {

namespace {

struct GenerateArgs {
  std::string templ, annotations, curve, out, samples_out, json;
  int hilbert = 0, turtle = 0, random_walk = 0;
  bool three_d = false;
  double step = 0.0;
  GenerateOptions options;
};

/// CURVE.json: {"points": [[x, y, z], ...], "tilt": [radians, ...]} (tilt optional).
Parameterization read_curve(const std::string& path) {
  std::ifstream in(path);
  INFERMOD_CHECK(in.good(), "cannot read curve file " << path);
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    INFERMOD_CHECK(false, path << ": not valid JSON (" << e.what() << ")");
  }
  INFERMOD_CHECK(j.is_object() && j.contains("points") && j["points"].is_array(),
                 path << ": expected {\"points\": [[x, y, z], ...], \"tilt\": [...]}");
  PointsD p(static_cast<Eigen::Index>(j["points"].size()), 3);
  for (std::size_t i = 0; i < j["points"].size(); ++i) {
    const auto& q = j["points"][i];
    INFERMOD_CHECK(q.is_array() && q.size() == 3 && q[0].is_number() && q[1].is_number() && q[2].is_number(),
                   path << ": points[" << i << "] must be [x, y, z]");
    for (int k = 0; k < 3; ++k) p(static_cast<Eigen::Index>(i), k) = q[k].get<double>();
  }
  std::vector<double> tilt;
  if (j.contains("tilt") && !j["tilt"].is_null()) {
    INFERMOD_CHECK(j["tilt"].is_array(), path << ": tilt must be a list of angles (radians)");
    for (const auto& t : j["tilt"]) {
      INFERMOD_CHECK(t.is_number(), path << ": tilt must hold numbers");
      tilt.push_back(t.get<double>());
    }
  }
  return make_parameterization(p, tilt);
}

nlohmann::json stats(const GenerateResult& r) {
  nlohmann::json j;
  const auto& c = r.counts;
  j["counts"] = {{"nodes", c.nodes}, {"edges", c.edges}, {"boundary_edges", c.boundary_edges},
                 {"anchor_nodes", c.anchor_nodes}, {"annotated_nodes", c.annotated_nodes},
                 {"template_samples", c.template_samples}, {"repetitions", c.repetitions},
                 {"fitted_patches", c.fitted_patches}, {"petri_steps", c.petri_steps}, {"trial_seeds", c.trial_seeds},
                 {"places", c.places}, {"transitions", c.transitions}, {"placed_samples", c.placed_samples},
                 {"removed_samples", c.removed_samples}, {"filler_samples", c.filler_samples}, {"joints", c.joints},
                 {"cut_triangles", c.cut_triangles}, {"split_edges", c.split_edges},
                 {"mesh_vertices", r.mesh.vertices.rows()}, {"mesh_faces", r.mesh.faces.rows()}};
  const auto& t = r.timings;
  j["seconds"] = {{"sampling", t.sampling}, {"fitting", t.fitting}, {"articulation", t.articulation},
                  {"solid", t.solid}, {"total", t.total}};
  nlohmann::json picks = nlohmann::json::array();
  for (const auto& p : r.picks) picks.push_back({{"set", p.set}, {"slot", p.slot}, {"repetition", p.repetition}, {"part", p.part}});
  j["interchange_picks"] = picks;
  j["stretch"] = r.stretch;
  j["sample_spacing"] = r.sample_spacing;
  j["node_spacing"] = r.node_spacing;
  j["cross_section_radius"] = r.cross_section_radius;
  j["axis"] = std::string(1, static_cast<char>('x' + r.axis));
  return j;
}

int run_generate(const GenerateArgs& a) {
  TerminalProgress progress;
  Stopwatch t;
  const Mesh mesh = read_mesh(a.templ);
  const Annotations ann = a.annotations.empty() ? Annotations{} : read_annotations(a.annotations);
  const int chosen = !a.curve.empty() + (a.hilbert > 0) + (a.turtle > 0) + (a.random_walk > 0);
  INFERMOD_CHECK(chosen == 1, "give exactly one of --curve, --hilbert, --turtle, --random-walk");
  const double step = a.step > 0 ? a.step : default_curve_step(mesh.vertices, ann);
  Parameterization curve;
  if (!a.curve.empty()) {
    curve = read_curve(a.curve);
  } else if (a.hilbert > 0) {
    curve = make_parameterization(hilbert_curve(a.hilbert, step, a.three_d));
  } else if (a.turtle > 0) {
    curve = make_parameterization(turtle_walk(a.turtle, step, a.three_d, a.options.seed));
  } else {
    RandomWalkOptions ro;
    ro.min_vertices = ro.max_vertices = a.random_walk;
    ro.min_segment = step;
    ro.clearance = step * 2.0 / 3.0;
    ro.max_turn_degrees = 100.0;
    ro.box = Eigen::Vector3d(3 * step, 3 * step, a.three_d ? 3 * step : 0.0) * std::max(1.0, std::sqrt(a.random_walk / 2.0));
    curve = make_parameterization(random_walk(ro, a.options.seed));
  }
  std::printf("read        %9zu faces   %7.3f s  (curve: %d points, length %g)\n", static_cast<std::size_t>(mesh.faces.rows()),
              t.seconds(), static_cast<int>(curve.points.rows()), curve.length());
  const GenerateResult r = generate_object(mesh.vertices, mesh.faces, ann, curve, a.options, progress);
  const auto& c = r.counts;
  std::printf("sampling    %9d nodes   %7.3f s  (%d samples, %d edges, %d crossing a boundary)\n", c.nodes,
              r.timings.sampling, c.template_samples, c.edges, c.boundary_edges);
  std::printf("fitting     %9d fits    %7.3f s  (%d repetitions, %d Petri steps, %d trial seeds)\n", c.fitted_patches,
              r.timings.fitting, c.repetitions, c.petri_steps, c.trial_seeds);
  std::printf("articulate  %9lld removed %7.3f s  (%lld filler samples, %d joints)\n",
              static_cast<long long>(c.removed_samples), r.timings.articulation,
              static_cast<long long>(c.filler_samples), c.joints);
  std::printf("solid       %9zu faces   %7.3f s  (%s)\n", static_cast<std::size_t>(r.mesh.faces.rows()), r.timings.solid,
              a.options.solid == GenerateSolid::Faces ? "template faces" : "samples, MLS + OpenVDB");
  std::printf("total                         %7.3f s\n", r.timings.total);
  const std::string lower = [&] {
    std::string s = a.out;
    for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
  }();
  if (lower.size() > 4 && lower.substr(lower.size() - 4) == ".obj") {
    write_obj(a.out, r.mesh);
  } else {
    INFERMOD_CHECK(lower.size() > 4 && lower.substr(lower.size() - 4) == ".ply", "--out " << a.out << ": write .ply or .obj");
    PointCloud v;
    v.positions = r.mesh.vertices;
    write_ply(a.out, v, r.mesh.faces);
  }
  if (!a.samples_out.empty()) {
    PointCloud s;
    s.positions = r.samples;
    s.normals = r.normals;
    write_ply(a.samples_out, s);
  }
  if (!a.json.empty()) {
    std::ofstream f(a.json);
    INFERMOD_CHECK(f.good(), "cannot write " << a.json);
    f << stats(r).dump(1) << "\n";
    INFERMOD_CHECK(!f.fail(), "failed writing " << a.json);
  }
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace

Verb add_generate_verb(CLI::App& app) {
  auto a = std::make_shared<GenerateArgs>();
  auto* sub = app.add_subcommand("generate", "New closed mesh from an annotated template along a curve (Ch. IV)");
  add_threads_option(sub);
  sub->add_option("--template", a->templ, "Template mesh (.ply or .obj)")->required()->check(CLI::ExistingFile);
  sub->add_option("--annotations", a->annotations, "Annotation sidecar JSON (docs/formats.md)")->check(CLI::ExistingFile);
  sub->add_option("--curve", a->curve, "Curve JSON {\"points\": [[x,y,z],...], \"tilt\": [...]}")->check(CLI::ExistingFile);
  sub->add_option("--hilbert", a->hilbert, "Hilbert curve of this order")->check(CLI::Range(1, 6));
  sub->add_option("--turtle", a->turtle, "Turtle walk of this many grid steps")->check(CLI::Range(1, 100000));
  sub->add_option("--random-walk", a->random_walk, "Random walk with this many vertices")->check(CLI::Range(2, 1000));
  sub->add_flag("--3d", a->three_d, "Generated curves fill 3D instead of the xy plane");
  sub->add_option("--step", a->step, "Grid step of generated curves (0 = 3 x the template's cross-section)")->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", a->options.seed, "Seed of sampling, generated curves and interchange picks")->capture_default_str();
  sub->add_option("--sample-spacing", a->options.sample_spacing, "Surface sample spacing (0 = diagonal / 50)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--node-spacing", a->options.node_spacing, "Patch (graph node) spacing (0 = diagonal / 10)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--support", a->options.support_required, "Fitted neighbors a patch needs before it is validated")->capture_default_str()->check(CLI::Range(1, 64));
  sub->add_option("--strip-width", a->options.strip_width, "Articulation strip width (0 = 1.5 x sample spacing)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--voxel", a->options.mesh.grid.voxel_size, "Voxel size of the solid (0 = 1.5 x sample spacing x stretch)")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-projection", [a](std::int64_t) { a->options.mesh.project = false; },
                "Skip the MLS projection before meshing (faster; sharp edges may leave small artefacts)");
  sub->add_option_function<std::string>(
         "--solid", [a](const std::string& v) { a->options.solid = v == "faces" ? GenerateSolid::Faces : GenerateSolid::Samples; },
         "Solid: samples (MLS + OpenVDB, the dissertation's; rounded edges) or faces (the template's own triangles carried "
         "along the curve; crisp edges)")
      ->check(CLI::IsMember({"samples", "faces"}))
      ->default_str("samples");
  sub->add_option("--out", a->out, "Output mesh (.ply or .obj)")->required();
  sub->add_option("--samples-out", a->samples_out, "Also write the placed samples with normals (.ply)");
  sub->add_option("--json", a->json, "Also write counts, timings and interchange picks as JSON");
  return {sub, [a]() { return run_generate(*a); }};
}

}  // namespace infermod::cli
