#pragma once
// Algorithm 3, structure recognition: from a fitted root prior, a breadth-first walk over the
// prior graph places every other patch of the template, fitting it to the cloud where data
// exist and inferring it where they do not, and rejects the object when the data contradict
// the template.
#include <vector>

#include "infermod/recognize/icp_refine.h"
#include "infermod/recognize/ring_score.h"

namespace infermod {

enum class NodeState : std::uint8_t {
  Unvisited = 0,
  Fitted,        ///< enough unskewed data that matched the prior: ICP-refined
  Inferred,      ///< too few or skewed data (occluded): placed by the propagated transform
  Contradicted,  ///< data that do not match the prior
};

struct StructureOptions {
  /// A node has enough data when its cloud patch holds at least this fraction of the points a
  /// fully seen patch would hold (the dissertation: 50% of the sub-sample count; here the count
  /// expected at the cloud's measured density, capped at the sub-sample count). In (0, 1].
  double min_sample_fraction = 0.5;
  /// The skew test: the data are skewed when the squared difference of the third-order moments
  /// (prior vs cloud, best sign choice) exceeds this. > 0.
  double max_skew_distance = 0.05;
  /// A node with data matches when s(p, c) >= match_similarity; below it the node contradicts.
  double match_similarity = 0.3;
  /// The object fails when contradicted nodes exceed this fraction of the nodes with data
  /// (fitted + contradicted), counted once at least min_evidence_nodes had data. The
  /// dissertation fails at the first contradiction (fraction 0); a scan's noise makes single
  /// nodes unreliable, so the default tolerates a few. In [0, 1].
  double max_contradiction_fraction = 0.25;
  int min_evidence_nodes = 4;
  IcpOptions icp;  ///< per-patch refinement (max_distance set by the caller: 20% of delta)
};

struct StructureResult {
  std::vector<NodeState> state;        ///< per prior
  std::vector<Similarity> transforms;  ///< per prior, template -> cloud (fitted or propagated)
  std::vector<double> similarity;      ///< per prior, s(p, c) where data existed, else 0
  std::vector<std::int32_t> cloud_points;  ///< per prior, points in its cloud patch
  int fitted = 0, inferred = 0, contradicted = 0;
  bool failed = false;
  double mean_similarity = 0.0;        ///< over fitted nodes
};

/// Runs the breadth-first walk from prior `root` fitted at root_to_cloud. The nodes of one BFS
/// frontier are independent (each starts from its parent's transform: the object is rigid, so
/// Eq. 3.8 carries the parent's alignment over unchanged) and are processed in parallel; the
/// parent of a node is its lowest-numbered neighbor in the previous frontier, so the result
/// does not depend on the thread count. expected_points is what a fully seen patch would
/// hold. Priors unreachable from the root stay Unvisited.
StructureResult recognize_structure(const CloudView& cloud, const TemplateModel& model, std::int32_t root,
                                    const Similarity& root_to_cloud, const PatchQuery& query, double expected_points,
                                    const SignatureComparator& comparator, const StructureOptions& options);

}  // namespace infermod
