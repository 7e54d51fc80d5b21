#pragma once
// The sweep stage of Reconstruct (beyond the dissertation): once the patch search has run out,
// each cluster of leftover points is searched for every template by point-pair voting
// (point_pair_voting.h), for objects scanned too sparsely for patch signatures. The voted
// poses go through the same start, walk and verification as patch hypotheses; the best
// verified one is proposed. A last pass votes over every leftover point at once, for an object
// an occluder split into pieces too far apart to link.
#include <deque>
#include <optional>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/recognize/hypothesis_search.h"
#include "infermod/recognize/point_pair_voting.h"
#include "infermod/reconstruct/reconstructed_object.h"

namespace infermod {

struct SceneView;
struct ReconstructStats;

/// When the sweep's objects face the compete stage too.
enum class SweepChallenge {
  Never,
  Noisy,   ///< when the cloud has position noise
  Always,
};

struct SweepStageOptions {
  bool enabled = true;                  ///< run the sweep (false: the dissertation's search alone)
  PointPairOptions voting;              ///< the point-pair tables and votes (the compete stage's votes too)
  int per_place = 2;                    ///< voted poses per place that go on to the walk, the best by the quick check; 0 = all
  SweepChallenge challenge = SweepChallenge::Noisy;
  std::int32_t small_cluster_points = 200;  ///< a cluster with fewer points ...
  std::int32_t small_cluster_poses = 18;    ///< ... gets this many voted poses per template (its votes are few and say less)
  double link_spacings = 3.0;           ///< a cluster links points closer than this many mean point spacings
  bool pool = true;                     ///< the last pass over every leftover point at once
  double pool_share = 0.1;              ///< ... keeps an object explaining this share of its points in each of two or more pieces
};

/// The sweep's queue of clusters and the candidates a pass left for the next.
class PointPairSweep {
 public:
  /// Clusters the active points (the largest first; those under min_points are dropped).
  void start(const SceneView& scene, std::int32_t min_points);
  bool started() const { return started_; }
  /// The next object the sweep finds on the current cloud, or none when every cluster is done.
  std::optional<ReconstructedObject> next(const SceneView& scene, std::int32_t min_points, ReconstructStats& stats,
                                          Progress& progress);

 private:
  bool queue_pooled_pass(const SceneView& scene, std::int32_t min_points);
  bool spans_pieces(const SceneView& scene, const ReconstructedObject& object) const;
  std::optional<ReconstructedObject> best_voted(const SceneView& scene, const std::vector<Hypothesis>& tries,
                                                ReconstructStats& stats);

  bool started_ = false;
  std::deque<Indices> clusters_;
  std::vector<std::int32_t> pool_piece_;   // once the pooled pass is queued: per point, its piece then
  std::vector<Hypothesis> runners_up_;     // voted poses that also passed in the last pass, best first
};

/// Every cluster of active points linked closer than link_spacings mean point spacings, in the
/// order of their first point.
std::vector<Indices> linked_pieces(const SceneView& scene);

}  // namespace infermod
