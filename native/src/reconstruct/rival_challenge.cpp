#include "infermod/reconstruct/rival_challenge.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <iterator>

#include "infermod/reconstruct/hypothesis_evaluation.h"
#include "infermod/reconstruct/scene_view.h"

namespace infermod {
namespace {

/// How many indices two index lists share.
std::size_t shared_points(Indices a, Indices b) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  Indices both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  return both.size();
}

/// challenge_seeds points spread evenly over the candidate's points.
Indices seeds_over(const Indices& points, int count) {
  Indices seeds;
  if (count <= 0) return seeds;
  const std::size_t step = std::max<std::size_t>(1, points.size() / static_cast<std::size_t>(count));
  for (std::size_t k = 0; k < points.size(); k += step) seeds.push_back(points[k]);
  return seeds;
}

/// The best-supported patch hypothesis of every other template at the seeds, any tolerance.
std::vector<Hypothesis> patch_rivals(const SceneView& scene, const ReconstructedObject& candidate) {
  const Indices seeds = seeds_over(candidate.removed_points, scene.options().compete.seeds);
  const auto& models = scene.models();
  const std::vector<Tolerances> loose(models.size(), Tolerances{1e-12, 0.0});
  HypothesisOptions ho = scene.context.hypothesis;
  ho.roots_per_seed = static_cast<int>(models.size());
  std::vector<std::vector<Hypothesis>> found(seeds.size());
  tbb::parallel_for(std::size_t{0}, seeds.size(), [&](std::size_t k) {
    found[k] = search_hypotheses(scene.cloud, models, loose, seeds[k], scene.context.expected, scene.context.comparator, ho);
  });
  std::vector<const Hypothesis*> rival(models.size(), nullptr);
  for (const auto& f : found)
    for (const auto& h : f) {
      const auto m = static_cast<std::size_t>(h.model);
      if (h.model != candidate.model && (!rival[m] || h.support > rival[m]->support)) rival[m] = &h;
    }
  std::vector<Hypothesis> tries;
  for (const auto* h : rival)
    if (h) tries.push_back(*h);
  return tries;
}

/// Poses every template (the candidate's own too) votes for among the active points its own
/// size would cover around the candidate: a small candidate on a big box's face sees only a
/// flat patch, which fits the box anywhere on that face.
std::vector<Hypothesis> voted_rivals(const SceneView& scene, const ReconstructedObject& candidate) {
  const CompeteStageOptions& o = scene.options().compete;
  const auto& models = scene.models();
  std::vector<Hypothesis> tries;
  if (o.point_pairs <= 0 || scene.context.pair_models.empty()) return tries;
  const TemplateModel& cm = scene.model(candidate.model);
  const Eigen::Vector3d c = box_center(cm, candidate.pose);
  PointPairOptions pp = scene.options().sweep.voting;
  pp.max_poses = o.point_pairs;
  pp.max_reference_points = o.reference_points;
  std::vector<std::vector<PoseVote>> votes(models.size());
  tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t m) {
    const double radius = 0.5 * std::max(cm.diameter * candidate.pose.scale, models[m].diameter);
    Indices around;
    for (const std::int32_t i : scene.cloud.candidates_within(c.cast<float>(), static_cast<float>(radius)))
      if (scene.cloud.active[static_cast<std::size_t>(i)]) around.push_back(i);
    votes[m] = vote_poses(scene.context.pair_models[m], scene.cloud.positions, scene.cloud.normals, around, pp);
  });
  for (std::size_t m = 0; m < models.size(); ++m)
    for (const PoseVote& v : votes[m]) tries.push_back(voted_hypothesis(scene, static_cast<std::int32_t>(m), v));
  return tries;
}

}  // namespace

bool same_place(const Eigen::Vector3d& a, double diameter_a, const Eigen::Vector3d& b, double diameter_b, double fraction) {
  return (a - b).norm() < fraction * std::max(diameter_a, diameter_b);
}

ReconstructedObject challenge(const SceneView& scene, ReconstructedObject best) {
  const CompeteStageOptions& o = scene.options().compete;
  if ((o.seeds <= 0 && o.point_pairs <= 0) || best.removed_points.empty()) return best;
  std::vector<Hypothesis> tries = patch_rivals(scene, best);
  for (Hypothesis& h : voted_rivals(scene, best)) tries.push_back(std::move(h));
  std::vector<Attempt> attempts(tries.size());
  const double incumbent = o.better_factor * best.verification.quality();
  tbb::parallel_for(std::size_t{0}, tries.size(), [&](std::size_t k) { attempts[k] = try_hypothesis(scene, tries[k], incumbent); });
  const TemplateModel& bm = scene.model(best.model);
  const Eigen::Vector3d center = box_center(bm, best.pose);
  const bool by_coverage = ranks_by_coverage(scene);
  for (auto& a : attempts) {
    if (a.outcome != Outcome::Kept) continue;
    const TemplateModel& am = scene.model(a.object->model);
    // Another place, unless the rival takes most of the incumbent's points (a small template
    // laid over part of a larger object sits far from that object's center).
    if (!same_place(box_center(am, a.object->pose), am.diameter, center, bm.diameter, o.same_place_fraction) &&
        shared_points(best.removed_points, a.object->removed_points) < o.shared_points_fraction * static_cast<double>(best.removed_points.size()))
      continue;
    const bool better = by_coverage ? rank(scene, a.object->verification) > o.better_factor * rank(scene, best.verification)
                                    : a.object->verification.quality() > o.better_factor * best.verification.quality() &&
                                          a.object->verification.explained_in_box > best.verification.explained_in_box;
    if (better) best = std::move(*a.object);
  }
  return best;
}

}  // namespace infermod
