#include "infermod/recognize/template_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "infermod/base/error.h"
#include "infermod/recognize/patch_descriptor.h"
#include "infermod/sampling/uniform_sampling.h"

namespace infermod {

namespace {

double signed_volume_times_6(const Mesh& mesh) {
  double volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).cast<double>();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).cast<double>();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).cast<double>();
    volume += a.dot(b.cross(c));
  }
  return volume;
}

}  // namespace

bool orient_mesh_outward(Mesh& mesh) {
  // The signed volume of an open surface depends on where the origin is (a sheet scanned from
  // a camera at the origin always reads negative), so an open mesh is judged with its boundary
  // loops closed.
  Mesh closed = mesh;
  fill_boundary_loops(closed);
  if (signed_volume_times_6(closed) >= 0.0) return false;
  mesh.faces.col(1).swap(mesh.faces.col(2));
  if (mesh.vertex_normals.rows() == mesh.vertices.rows()) mesh.vertex_normals = -mesh.vertex_normals;
  return true;
}

int fill_boundary_loops(Mesh& mesh) {
  // Directed boundary edges: an edge a->b of a face whose reverse b->a belongs to no face.
  std::map<std::pair<std::int32_t, std::int32_t>, int> directed;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int e = 0; e < 3; ++e) ++directed[{mesh.faces(f, e), mesh.faces(f, (e + 1) % 3)}];
  std::map<std::int32_t, std::int32_t> next;  // along the hole: b -> a for boundary edge a -> b
  for (const auto& [edge, count] : directed)
    if (!directed.count({edge.second, edge.first}) && count == 1) next[edge.second] = edge.first;
  std::vector<Eigen::Vector3f> new_vertices;
  std::vector<Eigen::Vector3i> new_faces;
  std::set<std::int32_t> used;
  int loops = 0;
  for (const auto& entry : next) {
    const std::int32_t start = entry.first;
    if (used.count(start)) continue;
    std::vector<std::int32_t> loop;
    std::int32_t v = start;
    while (!used.count(v) && next.count(v)) {
      used.insert(v);
      loop.push_back(v);
      v = next[v];
    }
    if (v != start || loop.size() < 3) continue;  // not a simple closed loop: leave it
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (const auto i : loop) c += mesh.vertices.row(i).transpose();
    c /= static_cast<float>(loop.size());
    const auto center = static_cast<std::int32_t>(mesh.vertices.rows() + static_cast<Eigen::Index>(new_vertices.size()));
    new_vertices.push_back(c);
    for (std::size_t k = 0; k < loop.size(); ++k) new_faces.push_back({loop[k], loop[(k + 1) % loop.size()], center});
    ++loops;
  }
  if (!loops) return 0;
  const Eigen::Index nv = mesh.vertices.rows(), nf = mesh.faces.rows();
  mesh.vertices.conservativeResize(nv + static_cast<Eigen::Index>(new_vertices.size()), 3);
  for (std::size_t k = 0; k < new_vertices.size(); ++k) mesh.vertices.row(nv + static_cast<Eigen::Index>(k)) = new_vertices[k].transpose();
  mesh.faces.conservativeResize(nf + static_cast<Eigen::Index>(new_faces.size()), 3);
  for (std::size_t k = 0; k < new_faces.size(); ++k) mesh.faces.row(nf + static_cast<Eigen::Index>(k)) = new_faces[k].transpose();
  mesh.vertex_normals.resize(0, 3);
  return loops;
}

double support_radius_for(const Mesh& mesh, const TemplateModelOptions& options, double cloud_density) {
  const double diagonal = (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).cast<double>().norm();
  double delta = options.analysis.delta > 0.0 ? options.analysis.delta : options.analysis.delta_fraction * diagonal;
  if (cloud_density > 0.0 && options.min_patch_points > 0.0) {
    const double needed = std::sqrt(options.min_patch_points / (3.14159265358979323846 * cloud_density));
    delta = std::max(delta, std::min(needed, options.max_delta_fraction * diagonal));
  }
  return delta;
}

TemplateModel prepare_template(const std::string& name, Mesh mesh, const TemplateModelOptions& options_in,
                               PriorLibrary* library, Progress& progress, double cloud_density) {
  TemplateModelOptions options = options_in;
  INFERMOD_CHECK(!name.empty(), "a template needs a name");
  INFERMOD_CHECK(mesh.vertices.rows() > 0 && mesh.faces.rows() > 0, "template " << name << " has no faces");
  validate_mesh(mesh, ("template " + name).c_str());
  INFERMOD_CHECK(options.dense_samples >= 100, "dense_samples must be >= 100, got " << options.dense_samples);
  INFERMOD_CHECK(options.min_root_weight >= 0.0 && options.min_root_weight <= 1.0,
                 "min_root_weight must be in [0, 1], got " << options.min_root_weight);
  TemplateModel m;
  m.name = name;
  m.winding_flipped = orient_mesh_outward(mesh);
  options.analysis.delta = support_radius_for(mesh, options, cloud_density);
  Mesh filled = mesh;
  m.holes_filled = options.fill_holes ? fill_boundary_loops(filled) : 0;
  m.mesh = std::move(mesh);
  m.closed_mesh = filled;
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
  if (m.holes_filled > 0) {
    // Samples on the caps only (the faces fill_boundary_loops appended), at about the
    // sub-samples' spacing, so solids close over the holes without the caps entering analysis.
    Mesh caps;
    caps.vertices = filled.vertices;
    caps.faces = filled.faces.bottomRows(filled.faces.rows() - m.mesh.faces.rows());
    const SurfaceMesh cap_surface = build_surface_mesh(caps.vertices, caps.faces);
    const double spacing = p.delta * std::sqrt(3.14159265358979323846 / std::max<std::int32_t>(1, p.options.subsample_count));
    UniformSamplingOptions co;
    co.count = std::max<std::int32_t>(10, static_cast<std::int32_t>(cap_surface.total_area / (spacing * spacing)));
    co.seed = so.seed + 1;
    co.relaxation.iterations = 0;
    const SurfaceSamples cs = uniform_sample_mesh(cap_surface, co);
    m.cap_samples = cs.positions;
    m.cap_normals.resize(cs.size(), 3);
    for (std::int32_t i = 0; i < cs.size(); ++i) m.cap_normals.row(i) = cap_surface.face_normals.row(cs.faces[static_cast<std::size_t>(i)]);
  }
  m.box_min = m.mesh.vertices.colwise().minCoeff().cast<double>().transpose();
  m.box_max = m.mesh.vertices.colwise().maxCoeff().cast<double>().transpose();
  m.diameter = (m.box_max - m.box_min).norm();
  return m;
}

}  // namespace infermod
