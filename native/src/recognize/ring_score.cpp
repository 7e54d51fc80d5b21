#include "infermod/recognize/ring_score.h"

#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

RingScore ring_score(const CloudView& cloud, const TemplateModel& model, std::int32_t root,
                     const Similarity& root_to_cloud, int r_max, const PatchQuery& query,
                     const SignatureComparator& comparator) {
  const TemplatePriors& p = model.priors;
  const NeighborGraph& g = p.graph;
  INFERMOD_CHECK(root >= 0 && root < p.size(), "ring score: prior " << root << " out of range");
  INFERMOD_CHECK(r_max >= 0 && r_max <= g.max_ring, "ring size r_max " << r_max << " outside 0.." << g.max_ring);
  RingScore out;
  double num = 0.0, den = 0.0;
  for (auto k = g.ring_offsets[static_cast<std::size_t>(root)]; k < g.ring_offsets[static_cast<std::size_t>(root) + 1]; ++k) {
    const int ring = g.ring_distance[static_cast<std::size_t>(k)];
    if (ring > r_max) break;  // nearer rings come first
    const std::int32_t j = g.ring_nodes[static_cast<std::size_t>(k)];
    ++out.nodes;
    // Eq. 3.8: the neighbor's position and normal carried into the cloud.
    const Eigen::Vector3d center = root_to_cloud.apply(p.samples.row(j).transpose());
    const Eigen::Vector3d normal = root_to_cloud.apply_normal(p.sample_normals.row(j).transpose());
    const CloudPatch c = construct_cloud_patch(cloud, center, normal, query.radius, query.alpha_degrees, p.options.omega,
                                               query.min_points);
    if (!c.has_signature()) continue;
    ++out.nodes_with_data;
    const double w = std::pow(0.5, ring);
    num += w * comparator.compare(model.descriptors.row(j).transpose(), c.signature).similarity;
    den += w;
  }
  out.score = den > 0.0 ? num / den : 0.0;
  return out;
}

}  // namespace infermod
