#pragma once
// GetRingScore of Algorithm 2 (Eqs. 3.8-3.9): a root match is confirmed by the priors around it.
// Each ring neighbor's position is carried into the cloud by the root's alignment, the cloud
// patch there is compared with the neighbor's prior, and the similarities are averaged with
// weights 0.5^ring.
#include "infermod/recognize/cloud_patch.h"
#include "infermod/recognize/patch_similarity.h"
#include "infermod/recognize/similarity.h"
#include "infermod/recognize/template_model.h"

namespace infermod {

struct PatchQuery {
  double radius = 0.0;        ///< support radius in the cloud (delta times the instance's scale)
  double alpha_degrees = 95;  ///< normal filter of the cloud patches
  int min_points = 8;         ///< a cloud patch with fewer points has no signature (treated as unseen)
};

struct RingScore {
  double score = 0.0;        ///< Eq. 3.9 over the neighbors that have data; 0 when none has
  int nodes = 0;             ///< ring neighbors within r_max
  int nodes_with_data = 0;   ///< of those, how many had a cloud patch with a signature
};

/// Eq. 3.9 for root prior `root` of model aligned by root_to_cloud (template -> cloud, the
/// T_{n->c} T_{p->n} of Eq. 3.8): neighbors up to r_max rings (0: no nodes and score 0; the
/// hypothesis search then lets the root alone decide). Neighbors whose cloud patch has too few
/// points are left out of both sums (they are unseen, not dissimilar). Thread-safe.
RingScore ring_score(const CloudView& cloud, const TemplateModel& model, std::int32_t root,
                     const Similarity& root_to_cloud, int r_max, const PatchQuery& query,
                     const SignatureComparator& comparator);

}  // namespace infermod
