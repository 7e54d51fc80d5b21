#include "infermod/recognize/structure_recognition.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {
namespace {

PointsD patch_rows(const PointsD& all, const std::vector<std::int64_t>& offsets, std::int32_t i) {
  const auto a = offsets[static_cast<std::size_t>(i)], b = offsets[static_cast<std::size_t>(i) + 1];
  return all.middleRows(a, b - a);
}

struct NodeOutcome {
  NodeState state = NodeState::Inferred;
  Similarity transform;
  double similarity = 0.0;
  std::int32_t points = 0;
};

NodeOutcome visit_node(const CloudView& cloud, const TemplateModel& model, std::int32_t j, const Similarity& parent,
                       const PatchQuery& query, int min_points, const SignatureComparator& comparator,
                       const StructureOptions& o) {
  const TemplatePriors& p = model.priors;
  NodeOutcome out;
  out.transform = parent;
  const Eigen::Vector3d center = parent.apply(p.samples.row(j).transpose());
  const Eigen::Vector3d normal = parent.apply_normal(p.sample_normals.row(j).transpose());
  const CloudPatch c = construct_cloud_patch(cloud, center, normal, query.radius, query.alpha_degrees, p.options.omega, min_points);
  out.points = static_cast<std::int32_t>(c.points.size());
  if (!c.has_signature()) return out;  // too few samples: occluded
  const SignatureMatch m = comparator.compare(model.descriptors.row(j).transpose(), c.signature);
  out.similarity = m.similarity;
  if (m.skew_distance > o.max_skew_distance) return out;  // skewed: partly occluded, place without ICP
  if (m.similarity < o.match_similarity) {
    out.state = NodeState::Contradicted;
    return out;
  }
  const IcpResult r = icp_refine(cloud, patch_rows(p.subsamples, p.subsample_offsets, j),
                                 patch_rows(p.subsample_normals, p.subsample_offsets, j), parent, o.icp);
  out.transform = r.transform;
  out.state = NodeState::Fitted;
  return out;
}

}  // namespace

StructureResult recognize_structure(const CloudView& cloud, const TemplateModel& model, std::int32_t root,
                                    const Similarity& root_to_cloud, const PatchQuery& query, double expected_points,
                                    const SignatureComparator& comparator, const StructureOptions& options) {
  const std::int32_t n = model.priors.size();
  INFERMOD_CHECK(root >= 0 && root < n, "structure recognition: root " << root << " out of range");
  StructureResult res;
  res.state.assign(static_cast<std::size_t>(n), NodeState::Unvisited);
  res.transforms.assign(static_cast<std::size_t>(n), root_to_cloud);
  res.similarity.assign(static_cast<std::size_t>(n), 0.0);
  res.cloud_points.assign(static_cast<std::size_t>(n), 0);
  StructureOptions o = options;
  if (model.tol_node > 0.0) o.match_similarity = model.tol_node;
  if (model.max_skew > 0.0) o.max_skew_distance = model.max_skew;
  const double cap = static_cast<double>(model.priors.options.subsample_count);
  const int min_points = std::max(query.min_points, static_cast<int>(std::ceil(o.min_sample_fraction * std::min(cap, expected_points))));

  res.state[static_cast<std::size_t>(root)] = NodeState::Fitted;
  res.fitted = 1;
  res.similarity[static_cast<std::size_t>(root)] = 1.0;
  std::vector<std::int32_t> frontier{root}, parent_of(static_cast<std::size_t>(n), -1);
  double similarity_sum = 0.0;
  while (!frontier.empty()) {
    std::vector<std::int32_t> next;
    for (const std::int32_t i : frontier)
      for (const std::int32_t j : model.adjacency[static_cast<std::size_t>(i)])
        if (res.state[static_cast<std::size_t>(j)] == NodeState::Unvisited && parent_of[static_cast<std::size_t>(j)] < 0) {
          parent_of[static_cast<std::size_t>(j)] = i;
          next.push_back(j);
        }
    std::sort(next.begin(), next.end());
    std::vector<NodeOutcome> outcomes(next.size());
    tbb::parallel_for(std::size_t{0}, next.size(), [&](std::size_t k) {
      const std::int32_t j = next[k];
      outcomes[k] = visit_node(cloud, model, j, res.transforms[static_cast<std::size_t>(parent_of[static_cast<std::size_t>(j)])],
                               query, min_points, comparator, o);
    });
    for (std::size_t k = 0; k < next.size(); ++k) {
      const auto j = static_cast<std::size_t>(next[k]);
      res.state[j] = outcomes[k].state;
      res.transforms[j] = outcomes[k].transform;
      res.similarity[j] = outcomes[k].similarity;
      res.cloud_points[j] = outcomes[k].points;
      if (outcomes[k].state == NodeState::Fitted) ++res.fitted, similarity_sum += outcomes[k].similarity;
      else if (outcomes[k].state == NodeState::Contradicted) ++res.contradicted;
      else ++res.inferred;
    }
    const int evidence = res.fitted + res.contradicted;
    if (evidence >= o.min_evidence_nodes && res.contradicted > o.max_contradiction_fraction * evidence) {
      res.failed = true;
      break;
    }
    frontier = std::move(next);
  }
  res.mean_similarity = res.fitted > 1 ? similarity_sum / (res.fitted - 1) : 0.0;
  return res;
}

}  // namespace infermod
