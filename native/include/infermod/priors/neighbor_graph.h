#pragma once
// BuildNeighborGraph of Algorithm 1: priors joined where their support spheres overlap
// (Ch. III B.1.b), with what ring matching (Eqs. 3.8-3.9) reads from each edge.
#include <array>
#include <cstdint>
#include <vector>

#include "infermod/priors/canonical_frame.h"

namespace infermod {

struct NeighborGraph {
  /// #E node pairs (i < j) whose support spheres overlap: |mu_i - mu_j| < 2 delta; sorted.
  std::vector<std::array<std::int32_t, 2>> edge_nodes;
  /// sigma_prior_offset of Eq. 3.8 per edge: mu_j - mu_i in template coordinates.
  PointsD offsets;
  /// mu_j expressed in node i's canonical frame, T_{i->n}(mu_j): the relative oriented offset that
  /// ring matching carries into cloud space with T_{n->c} (Eq. 3.8).
  PointsD canonical_offsets;
  /// Per edge, the 4x4 similarity T_{j->n} T_{i->n}^-1: it maps node i's canonical frame onto
  /// node j's (so relative[e] * T_{i->n} = T_{j->n}). From j to i use its inverse.
  std::vector<Eigen::Matrix4d> relative;
  /// Rings (Eq. 3.9): for node i, ring_nodes[ring_offsets[i] .. ring_offsets[i+1]) are the nodes
  /// at graph distance 1..max_ring from i (by breadth-first search), with that distance in
  /// ring_distance, nearer rings first.
  int max_ring = 2;
  std::vector<std::int64_t> ring_offsets;
  std::vector<std::int32_t> ring_nodes;
  std::vector<std::uint8_t> ring_distance;

  std::int32_t node_count() const { return ring_offsets.empty() ? 0 : static_cast<std::int32_t>(ring_offsets.size() - 1); }
  std::int32_t edge_count() const { return static_cast<std::int32_t>(edge_nodes.size()); }
};

/// Builds the neighbor graph of the samples (#S by 3) with their canonical frames (one per
/// sample) and support radius delta; rings up to max_ring (0..8; the dissertation uses 0..2).
/// Throws Error for mismatched sizes, delta <= 0 or max_ring out of range.
NeighborGraph build_neighbor_graph(const PointsD& samples, const std::vector<CanonicalFrame>& frames, double delta,
                                   int max_ring = 2);

/// Number of connected components of the graph (0 for a graph without nodes).
int connected_components(const NeighborGraph& graph);

}  // namespace infermod
