#include "infermod/recognize/template_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "infermod/core/error.h"
#include "infermod/recognize/patch_descriptor.h"
#include "infermod/sampling/uniform_sampling.h"

namespace infermod {

bool orient_mesh_outward(Mesh& mesh) {
  double volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).cast<double>();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).cast<double>();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).cast<double>();
    volume += a.dot(b.cross(c));
  }
  if (volume >= 0.0) return false;
  mesh.faces.col(1).swap(mesh.faces.col(2));
  if (mesh.vertex_normals.rows() == mesh.vertices.rows()) mesh.vertex_normals = -mesh.vertex_normals;
  return true;
}

TemplateModel prepare_template(const std::string& name, Mesh mesh, const TemplateModelOptions& options,
                               PriorLibrary* library, Progress& progress) {
  INFERMOD_CHECK(!name.empty(), "a template needs a name");
  INFERMOD_CHECK(mesh.vertices.rows() > 0 && mesh.faces.rows() > 0, "template " << name << " has no faces");
  validate_mesh(mesh, ("template " + name).c_str());
  INFERMOD_CHECK(options.dense_samples >= 100, "dense_samples must be >= 100, got " << options.dense_samples);
  INFERMOD_CHECK(options.min_root_weight >= 0.0 && options.min_root_weight <= 1.0,
                 "min_root_weight must be in [0, 1], got " << options.min_root_weight);
  TemplateModel m;
  m.name = name;
  m.winding_flipped = orient_mesh_outward(mesh);
  m.mesh = std::move(mesh);
  const auto start = std::chrono::steady_clock::now();
  if (library) {
    m.priors = library->ensure(name, m.mesh.vertices, m.mesh.faces, options.analysis, progress, &m.priors_reused);
  } else {
    m.priors = analyze_template(m.mesh.vertices, m.mesh.faces, options.analysis, progress);
  }
  m.analysis_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const TemplatePriors& p = m.priors;
  Eigen::VectorXd w = p.feature_weights.cwiseProduct(p.occlusion_weights);
  const double wmax = w.size() ? w.maxCoeff() : 0.0;
  for (std::int32_t i = 0; i < p.size(); ++i)
    if (w[i] >= options.min_root_weight * wmax && w[i] > 0.0) m.root_candidates.push_back(i);
  std::stable_sort(m.root_candidates.begin(), m.root_candidates.end(), [&](std::int32_t a, std::int32_t b) { return w[a] > w[b]; });

  m.descriptors.resize(p.size(), p.signatures.cols() + kNormalMomentCount);
  for (std::int32_t i = 0; i < p.size(); ++i) {
    const auto a = p.subsample_offsets[static_cast<std::size_t>(i)], b = p.subsample_offsets[static_cast<std::size_t>(i) + 1];
    m.descriptors.row(i) = patch_descriptor(p.signatures.row(i).transpose(), p.frames[static_cast<std::size_t>(i)],
                                            p.subsample_normals.middleRows(a, b - a)).transpose();
  }
  m.adjacency.assign(static_cast<std::size_t>(p.size()), {});
  for (const auto& e : p.graph.edge_nodes) {
    m.adjacency[static_cast<std::size_t>(e[0])].push_back(e[1]);
    m.adjacency[static_cast<std::size_t>(e[1])].push_back(e[0]);
  }
  for (auto& a : m.adjacency) std::sort(a.begin(), a.end());

  const SurfaceMesh surface = build_surface_mesh(m.mesh.vertices, m.mesh.faces);
  UniformSamplingOptions so;
  so.count = options.dense_samples;
  so.seed = options.analysis.seed ^ 0x5EEDull;
  so.relaxation.iterations = 0;
  const SurfaceSamples s = uniform_sample_mesh(surface, so);
  m.dense = s.positions;
  m.dense_normals.resize(s.size(), 3);
  for (std::int32_t i = 0; i < s.size(); ++i) m.dense_normals.row(i) = surface.face_normals.row(s.faces[static_cast<std::size_t>(i)]);
  m.dense_tree = std::make_shared<const KdTree>(m.dense.cast<float>());
  m.dense_spacing = std::sqrt(surface.total_area / static_cast<double>(std::max<std::int32_t>(1, s.size())));
  m.box_min = m.mesh.vertices.colwise().minCoeff().cast<double>().transpose();
  m.box_max = m.mesh.vertices.colwise().maxCoeff().cast<double>().transpose();
  m.diameter = (m.box_max - m.box_min).norm();
  return m;
}

}  // namespace infermod
