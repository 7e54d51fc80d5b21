#include "infermod/reconstruct/point_pair_sweep.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <unordered_map>

#include "infermod/reconstruct/candidate_checks.h"
#include "infermod/reconstruct/hypothesis_evaluation.h"
#include "infermod/reconstruct/reconstruct_result.h"
#include "infermod/reconstruct/rival_challenge.h"
#include "infermod/reconstruct/turn_choice.h"
#include "infermod/reconstruct/scene_view.h"

namespace infermod {
namespace {

/// Without a measured density, points link within this fraction of the smallest delta.
constexpr double kFallbackSpacingDeltas = 0.25;

/// The points of cluster that are still active.
Indices active_points(const SceneView& scene, const Indices& cluster) {
  Indices pts;
  for (const std::int32_t i : cluster)
    if (scene.cloud.active[static_cast<std::size_t>(i)]) pts.push_back(i);
  return pts;
}

/// The voted poses of every template among pts, as hypotheses. A small cluster's votes are few
/// (the right pose of a 30-point object may win with 8), so their ranking says less: more of
/// them are tried.
std::vector<Hypothesis> voted_tries(const SceneView& scene, const Indices& pts) {
  const SweepStageOptions& o = scene.options().sweep;
  const auto& models = scene.models();
  PointPairOptions ppo = o.voting;
  if (static_cast<std::int32_t>(pts.size()) < o.small_cluster_points) ppo.max_poses = std::max(ppo.max_poses, o.small_cluster_poses);
  std::vector<std::vector<PoseVote>> votes(models.size());
  tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t m) {
    votes[m] = vote_poses(scene.context.pair_models[m], scene.cloud.positions, scene.cloud.normals, pts, ppo);
  });
  std::vector<Hypothesis> tries;
  for (std::size_t m = 0; m < models.size(); ++m)
    for (const PoseVote& v : votes[m]) tries.push_back(voted_hypothesis(scene, static_cast<std::int32_t>(m), v));
  return tries;
}

/// Of the starts that passed, the ones that go on to the walk: several templates' votes, and
/// several poses of one template, land on one object, and only per_place of them there (the
/// best by the quick check) pay for it. Sorted by index.
std::vector<std::size_t> starts_worth_walking(const SceneView& scene, const std::vector<Hypothesis>& tries,
                                              const std::vector<StartPose>& starts) {
  const int per_place = scene.options().sweep.per_place;
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < tries.size(); ++k)
    if (starts[k].ok) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return starts[a].quality > starts[b].quality; });
  std::vector<std::size_t> chosen;
  std::vector<std::pair<Eigen::Vector3d, double>> places;  // center and diameter of each chosen start
  for (const std::size_t k : order) {
    const TemplateModel& m = scene.model(tries[k].model);
    const Eigen::Vector3d c = box_center(m, starts[k].pose);
    const double d = m.diameter * starts[k].pose.scale;
    int there = 0;
    for (const auto& [pc, pd] : places) there += same_place(pc, pd, c, d, scene.options().compete.same_place_fraction);
    if (per_place > 0 && starts[k].quality > -1e300 && there >= per_place) continue;
    chosen.push_back(k);
    places.emplace_back(c, d);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace

std::vector<Indices> linked_pieces(const SceneView& scene) {
  const auto& mask = scene.cloud.active;
  const double density = scene.prepared.density;
  const double spacing = density > 0.0 ? 1.0 / std::sqrt(density) : kFallbackSpacingDeltas * scene.context.min_delta;
  const auto link = static_cast<float>(scene.options().sweep.link_spacings * spacing);
  std::vector<std::uint8_t> seen(mask.size(), 0);
  std::vector<Indices> found;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i] || seen[i]) continue;
    Indices members{static_cast<std::int32_t>(i)};
    seen[i] = 1;
    for (std::size_t k = 0; k < members.size(); ++k)
      for (const std::int32_t j : scene.cloud.candidates_within(scene.cloud.positions.row(members[k]).transpose(), link))
        if (mask[static_cast<std::size_t>(j)] && !seen[static_cast<std::size_t>(j)]) seen[static_cast<std::size_t>(j)] = 1, members.push_back(j);
    found.push_back(std::move(members));
  }
  return found;
}

void PointPairSweep::start(const SceneView& scene, std::int32_t min_points) {
  started_ = true;
  std::vector<Indices> found;
  for (Indices& c : linked_pieces(scene))
    if (static_cast<std::int32_t>(c.size()) >= min_points) found.push_back(std::move(c));
  std::stable_sort(found.begin(), found.end(), [](const Indices& a, const Indices& b) { return a.size() > b.size(); });
  clusters_.assign(std::make_move_iterator(found.begin()), std::make_move_iterator(found.end()));
}

bool PointPairSweep::queue_pooled_pass(const SceneView& scene, std::int32_t min_points) {
  if (!scene.options().sweep.pool || !pool_piece_.empty()) return false;
  pool_piece_.assign(scene.cloud.active.size(), -1);
  Indices all;
  const std::vector<Indices> pieces = linked_pieces(scene);
  for (std::size_t p = 0; p < pieces.size(); ++p)
    for (const std::int32_t i : pieces[p]) pool_piece_[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(p), all.push_back(i);
  if (pieces.size() < 2 || static_cast<std::int32_t>(all.size()) < min_points) return false;
  std::sort(all.begin(), all.end());
  clusters_.push_back(std::move(all));
  return true;
}

bool PointPairSweep::spans_pieces(const SceneView& scene, const ReconstructedObject& obj) const {
  if (pool_piece_.empty()) return true;
  std::unordered_map<std::int32_t, std::size_t> in_piece;
  for (const std::int32_t i : obj.removed_points)
    if (const std::int32_t p = pool_piece_[static_cast<std::size_t>(i)]; p >= 0) ++in_piece[p];
  const double least = scene.options().sweep.pool_share * static_cast<double>(obj.removed_points.size());
  int large = 0;
  for (const auto& [piece, count] : in_piece)
    if (static_cast<double>(count) >= least) ++large;
  return large >= 2;
}

std::optional<ReconstructedObject> PointPairSweep::next(const SceneView& scene, std::int32_t min_points, ReconstructStats& stats,
                                                        Progress& progress) {
  // A pass over a cluster that holds several objects yields several; the runners-up are tried
  // again on the changed cloud first, before the cluster is voted on again.
  if (!runners_up_.empty()) {
    const std::vector<Hypothesis> tries = std::move(runners_up_);
    runners_up_.clear();
    if (auto best = best_voted(scene, tries, stats)) return best;
  }
  while (!clusters_.empty() || queue_pooled_pass(scene, min_points)) {
    const Indices pts = active_points(scene, clusters_.front());
    if (static_cast<std::int32_t>(pts.size()) < min_points) {
      clusters_.pop_front();
      continue;
    }
    ++stats.sweep_clusters;
    progress.step(0.99, "point-pair sweep: " + std::to_string(scene.kept.size()) + " objects, cluster of " + std::to_string(pts.size()) +
                            " points, " + std::to_string(clusters_.size() - 1) + " more clusters");
    if (auto best = best_voted(scene, voted_tries(scene, pts), stats)) return best;
    clusters_.pop_front();
  }
  return std::nullopt;
}

std::optional<ReconstructedObject> PointPairSweep::best_voted(const SceneView& scene, const std::vector<Hypothesis>& tries,
                                                              ReconstructStats& stats) {
  std::vector<StartPose> starts(tries.size());
  tbb::parallel_for(std::size_t{0}, tries.size(), [&](std::size_t k) { starts[k] = start_pose(scene, tries[k]); });
  const std::vector<std::size_t> chosen = starts_worth_walking(scene, tries, starts);
  std::vector<Attempt> attempts(tries.size());
  tbb::parallel_for(std::size_t{0}, chosen.size(), [&](std::size_t c) { attempts[chosen[c]] = finish_hypothesis(scene, tries[chosen[c]], starts[chosen[c]]); });
  std::vector<std::size_t> passed;
  for (std::size_t k = 0; k < attempts.size(); ++k) {
    // A start left out at a place with better ones did not fail: it is not counted.
    if (starts[k].ok && !std::binary_search(chosen.begin(), chosen.end(), k)) continue;
    count_outcome(attempts[k].outcome, stats);
    if (attempts[k].outcome == Outcome::Kept && spans_pieces(scene, *attempts[k].object)) passed.push_back(k);
  }
  if (passed.empty()) return std::nullopt;
  // Best rank first; ties go to the earlier hypothesis (deterministic).
  std::stable_sort(passed.begin(), passed.end(), [&](std::size_t a, std::size_t b) {
    return rank(scene, attempts[a].object->verification) > rank(scene, attempts[b].object->verification);
  });
  for (std::size_t r = 1; r < passed.size(); ++r) runners_up_.push_back(tries[passed[r]]);
  ReconstructedObject best = std::move(*attempts[passed.front()].object);
  const SweepChallenge when = scene.options().sweep.challenge;
  if (when == SweepChallenge::Always || (when == SweepChallenge::Noisy && scene.noisy())) best = challenge(scene, std::move(best));
  best = polished(scene, choose_turn(scene, std::move(best)));
  stats.turns += best.turned;
  best.found_by = "point pairs";
  ++stats.sweep_objects;
  return best;
}

}  // namespace infermod
