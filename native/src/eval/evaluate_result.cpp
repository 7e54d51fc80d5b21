#include "infermod/eval/evaluate_result.h"

#include <cmath>
#include <filesystem>

#include "infermod/base/error.h"
#include "infermod/io/read_file.h"

namespace infermod {

namespace {

std::string resolve(const std::string& base, const std::string& path) {
  std::filesystem::path p(path);
  return p.is_relative() ? (std::filesystem::path(base) / p).string() : path;
}

}  // namespace

EvaluationReport evaluate_result(const Scene& truth, const std::string& truth_dir, const RecognitionResult& result,
                                 const std::string& result_dir, const EvaluationOptions& o, Progress& progress) {
  INFERMOD_CHECK(o.chamfer_samples >= 10, "eval: chamfer_samples must be >= 10, got " << o.chamfer_samples);
  validate_scene(truth);
  progress.step(0.0, "eval: reading templates");
  TemplateSet templates;
  const std::vector<Mesh> truth_meshes = load_scene_templates(truth, truth_dir);
  for (std::size_t i = 0; i < truth.templates.size(); ++i) {
    templates.names.push_back(truth.templates[i].name);
    templates.meshes.push_back(truth_meshes[i]);
  }
  for (const auto& t : result.templates) {
    if (templates.index(t.name) >= 0) continue;
    try {
      templates.names.push_back(t.name);
      templates.meshes.push_back(read_mesh(resolve(result_dir, t.path)));
    } catch (const Error& e) {
      throw Error("result template \"" + t.name + "\": " + e.what());
    }
  }

  EvaluationReport report;
  progress.step(0.1, "eval: matching objects");
  report.match = match_objects(truth.objects, result.objects, templates, o.match);

  std::vector<Mesh> truth_posed(truth.objects.size());
  for (std::size_t j = 0; j < truth.objects.size(); ++j) truth_posed[j] = posed_object_mesh(truth, truth_meshes, j);

  // Reconstructed object meshes.
  std::vector<Mesh> object_meshes;
  double true_volume = 0;
  for (std::size_t i = 0; i < result.objects.size(); ++i) {
    const FoundObject& f = result.objects[i];
    if (f.mesh.empty()) continue;
    progress.step(0.3 + 0.4 * i / result.objects.size(), "eval: object meshes");
    ObjectMeshMetrics m;
    m.found = static_cast<int>(i);
    Mesh mesh;
    try {
      mesh = read_mesh(resolve(result_dir, f.mesh));
    } catch (const Error& e) {
      throw Error("result objects[" + std::to_string(i) + "].mesh: " + e.what());
    }
    m.topology = mesh_topology(mesh);
    if (o.self_intersections) m.self_intersections = count_self_intersections(mesh);
    m.truth = report.match.found[i].truth;
    if (m.truth < 0 && !truth_posed.empty()) {  // compare with the nearest true object
      const Eigen::Vector3f c = 0.5f * (mesh.vertices.colwise().minCoeff() + mesh.vertices.colwise().maxCoeff());
      double best = HUGE_VAL;
      for (std::size_t j = 0; j < truth_posed.size(); ++j) {
        const Eigen::Vector3f cj = 0.5f * (truth_posed[j].vertices.colwise().minCoeff() + truth_posed[j].vertices.colwise().maxCoeff());
        if ((c - cj).norm() < best) best = (c - cj).norm(), m.truth = static_cast<int>(j);
      }
    }
    if (m.truth >= 0) {
      const Mesh& t = truth_posed[m.truth];
      const ChamferResult ch = chamfer_distance(mesh, t, o.chamfer_samples, o.match.seed);
      m.chamfer_percent = 100.0 * ch.chamfer / report.match.truth[m.truth].diameter;
      const MeshTopology tt = mesh_topology(t);
      if (m.topology.watertight && tt.watertight) {
        const double vt = std::abs(enclosed_volume(t));
        m.volume_ratio = vt > 0 ? std::abs(enclosed_volume(mesh)) / vt : -1;
        true_volume += vt;
      }
    }
    report.meshes.push_back(m);
    object_meshes.push_back(std::move(mesh));
  }
  if (object_meshes.size() > 1) {
    progress.step(0.7, "eval: interpenetration");
    report.interpenetration = interpenetration_volume(object_meshes, o.overlap_cell, progress);
    report.interpenetration_fraction = true_volume > 0 ? report.interpenetration.total / true_volume : 0;
  }
  if (!result.scene_mesh.empty()) {
    progress.step(0.85, "eval: scene surface");
    Mesh surface;
    try {
      surface = read_mesh(resolve(result_dir, result.scene_mesh));
    } catch (const Error& e) {
      throw Error(std::string("result scene_mesh: ") + e.what());
    }
    report.scene_surface = scene_surface_metrics(surface, truth_posed, o.scene_surface);
  }
  progress.report(1.0, "eval: done");
  return report;
}

}  // namespace infermod
