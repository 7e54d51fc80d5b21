#include "infermod/generate/patch_graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "infermod/base/error.h"
#include "infermod/sampling/repulsion_relaxation.h"
#include "infermod/spatial/kd_tree.h"

namespace infermod {

namespace {

/// Floors on the sample counts, so a tiny template or a huge spacing still gives a graph with
/// a few patches and each patch a few samples.
constexpr std::int32_t kMinSurfaceSamples = 16;
constexpr std::int32_t kMinNodes = 8;
/// The patch samples draw from another random stream than the surface samples of the same seed.
constexpr std::uint64_t kNodeSeedSalt = 0x9e3779b97f4a7c15ull;

/// Samples at spacing d in a hexagonal packing cover sqrt(3)/2 d^2 each.
double hexagonal_count(double area, double spacing) { return area / (std::sqrt(3.0) / 2.0 * spacing * spacing); }

/// Sample classes: 0..2 = axial region of a sample outside every interchange part; 3 + g =
/// part g (global part index over all sets).
struct SampleClasses {
  std::vector<std::int32_t> part_base;  ///< first global part index of each set
  std::int32_t count = 3;
  explicit SampleClasses(const ResolvedAnnotations& ra) {
    for (const int pc : ra.part_counts) {
      part_base.push_back(count - 3);
      count += pc;
    }
  }
  std::int32_t of(const SampleLabels& l, std::size_t i) const {
    if (l.set[i] >= 0) return 3 + part_base[l.set[i]] + l.part[i];
    return static_cast<std::int32_t>(l.region[i]);
  }
};

SurfaceSamples relaxed_samples(const SurfaceMesh& mesh, std::int32_t count, std::uint64_t seed, int iterations) {
  SurfaceSamples s = sample_area_weighted(mesh, count, seed);
  if (iterations > 0) {
    RelaxationOptions ro;
    ro.iterations = iterations;
    relax_samples(mesh, s, ro);
  }
  return s;
}

/// Adds, for every class that has surface samples but no node, the surface sample nearest the
/// class centroid as a node.
void add_nodes_for_empty_classes(const PatchGraph& g, const SampleClasses& cls, SurfaceSamples& nodes) {
  const std::size_t nd = g.samples.faces.size();
  std::vector<Eigen::Vector3d> sum(cls.count, Eigen::Vector3d::Zero());
  std::vector<std::int64_t> samples_in(cls.count, 0), nodes_in(cls.count, 0);
  for (std::size_t i = 0; i < nd; ++i) {
    const auto c = cls.of(g.sample_labels, i);
    sum[c] += g.samples.positions.row(static_cast<Eigen::Index>(i)).transpose();
    ++samples_in[c];
  }
  for (std::size_t i = 0; i < g.node_labels.region.size(); ++i) ++nodes_in[cls.of(g.node_labels, i)];
  for (std::int32_t c = 0; c < cls.count; ++c) {
    if (samples_in[c] == 0 || nodes_in[c] > 0) continue;
    const Eigen::Vector3d centroid = sum[c] / static_cast<double>(samples_in[c]);
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < nd; ++i)
      if (cls.of(g.sample_labels, i) == c) {
        const double d = (g.samples.positions.row(static_cast<Eigen::Index>(i)).transpose() - centroid).squaredNorm();
        if (d < bd) bd = d, best = i;
      }
    const Eigen::Index r = nodes.positions.rows();
    nodes.positions.conservativeResize(r + 1, 3);
    nodes.positions.row(r) = g.samples.positions.row(static_cast<Eigen::Index>(best));
    nodes.faces.push_back(g.samples.faces[best]);
  }
}

void check_every_part_has_a_node(const ResolvedAnnotations& ra, const SampleLabels& nl) {
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(ra.part_counts.size()); ++s)
    for (std::int32_t k = 0; k < ra.part_counts[s]; ++k) {
      bool any = false;
      for (std::size_t i = 0; i < nl.set.size() && !any; ++i) any = nl.set[i] == s && nl.part[i] == k;
      INFERMOD_CHECK(any, "annotations: part " << k << " of interchange set \"" << ra.set_names[s]
                                               << "\" got no samples; enlarge it or use a smaller sample_spacing");
    }
}

/// Each surface sample goes to the nearest node of its own class.
std::vector<Indices> assign_samples_to_nodes(const PatchGraph& g, const SampleClasses& cls) {
  const auto n_nodes = static_cast<std::int32_t>(g.nodes.positions.rows());
  std::vector<Indices> owned(static_cast<std::size_t>(n_nodes));
  std::vector<Indices> class_nodes(cls.count);
  for (std::int32_t i = 0; i < n_nodes; ++i)
    class_nodes[cls.of(g.node_labels, static_cast<std::size_t>(i))].push_back(i);
  std::vector<std::unique_ptr<KdTree>> trees(cls.count);
  for (std::int32_t c = 0; c < cls.count; ++c) {
    if (class_nodes[c].empty()) continue;
    Points p(static_cast<Eigen::Index>(class_nodes[c].size()), 3);
    for (std::size_t k = 0; k < class_nodes[c].size(); ++k)
      p.row(static_cast<Eigen::Index>(k)) = g.nodes.positions.row(class_nodes[c][k]).cast<float>();
    trees[c] = std::make_unique<KdTree>(p);
  }
  for (std::size_t i = 0; i < g.samples.faces.size(); ++i) {
    const auto c = cls.of(g.sample_labels, i);
    const Eigen::Vector3f q = g.samples.positions.row(static_cast<Eigen::Index>(i)).transpose().cast<float>();
    owned[class_nodes[c][trees[c]->knn(q, 1)[0]]].push_back(static_cast<std::int32_t>(i));
  }
  return owned;
}

/// Neighbor graph: nodes whose support spheres (radius node_spacing) overlap.
void connect_overlapping_nodes(PatchGraph& g, double node_spacing) {
  const auto n_nodes = static_cast<std::int32_t>(g.nodes.positions.rows());
  g.adjacency.assign(static_cast<std::size_t>(n_nodes), {});
  const Points p = g.nodes.positions.cast<float>();
  const KdTree tree(p);
  for (std::int32_t i = 0; i < n_nodes; ++i) {
    const Indices nb = tree.radius(p.row(i).transpose(), static_cast<float>(2 * node_spacing));
    for (const auto j : nb)
      if (j > i) g.edges.push_back({i, j});
  }
  std::sort(g.edges.begin(), g.edges.end());
  for (const auto& e : g.edges) {
    g.adjacency[e[0]].push_back(e[1]);
    g.adjacency[e[1]].push_back(e[0]);
  }
  for (auto& a : g.adjacency) std::sort(a.begin(), a.end());
}

}  // namespace

PatchGraph build_patch_graph(const SurfaceMesh& sm, const ResolvedAnnotations& ra, const PatchGraphOptions& o) {
  const double h = o.sample_spacing, delta = o.node_spacing;
  const double dense_count = hexagonal_count(sm.total_area, h);
  INFERMOD_CHECK(dense_count <= kMaxSurfaceSamples, "generate: sample_spacing "
                                                        << h << " would put " << dense_count
                                                        << " samples on the template (limit 5 million)");
  PatchGraph g;
  g.samples = relaxed_samples(sm, std::max(kMinSurfaceSamples, static_cast<std::int32_t>(std::ceil(dense_count))),
                              o.seed, o.relax_iterations);
  const auto node_target =
      std::max(kMinNodes, static_cast<std::int32_t>(std::ceil(hexagonal_count(sm.total_area, delta))));
  SurfaceSamples nodes = relaxed_samples(sm, node_target, o.seed ^ kNodeSeedSalt, kNodeRelaxIterations);
  const std::size_t nd = g.samples.faces.size();
  g.sample_normals.resize(static_cast<Eigen::Index>(nd), 3);
  for (std::size_t i = 0; i < nd; ++i)
    g.sample_normals.row(static_cast<Eigen::Index>(i)) = sm.face_normals.row(g.samples.faces[i]);
  g.sample_labels = label_samples(ra, g.samples.positions, g.samples.faces);
  INFERMOD_CHECK(g.sample_labels.anchor_count > 0,
                 "template has no anchor samples: the annotations cover all of it; leave some "
                 "of the template outside the repeat and interchange regions");
  const SampleClasses cls(ra);
  g.node_labels = label_samples(ra, nodes.positions, nodes.faces);
  add_nodes_for_empty_classes(g, cls, nodes);
  g.nodes = std::move(nodes);
  g.node_labels = label_samples(ra, g.nodes.positions, g.nodes.faces);
  check_every_part_has_a_node(ra, g.node_labels);
  g.owned = assign_samples_to_nodes(g, cls);
  connect_overlapping_nodes(g, delta);
  INFERMOD_CHECK(g.node_labels.anchor_count > 0,
                 "template has no anchor samples: no patch lies outside the annotated regions; "
                 "leave more of the template unannotated or use a smaller node_spacing");
  return g;
}

}  // namespace infermod
