#pragma once
// The search stage of Reconstruct (Algorithm 2 over the scene, B.3.b "Incremental
// Recognition"): seeds handed out a round at a time by the seed octree, root and ring matching
// at each, the hypotheses that pass queued in order, and the tolerance schedule that relaxes
// tol_root and tol_ring when the seeds run out of matches.
#include <deque>
#include <vector>

#include "infermod/recognize/hypothesis_search.h"
#include "infermod/recognize/patch_similarity.h"
#include "infermod/recognize/seed_octree.h"

namespace infermod {

struct ReconstructOptions;
struct ReconstructStats;

struct SearchStageOptions {
  int ring = 2;                         ///< r_max of Eq. 3.9; 0 = the root alone decides
  int min_points = 8;                   ///< a seed patch needs at least this many points
  double min_point_fraction = 0.3;      ///< ... and this share of what a fully seen patch holds
  int roots_per_seed = 3;               ///< templates per seed whose best root gets an alignment and a ring test
  bool search_alignments = true;        ///< try the axis flips and spins a canonical frame leaves open (false: Eq. 3.10's one alignment)
  double spin_ratio = 0.6;              ///< spin a patch whose second variance exceeds this share of its first
  int spin_steps = 8;                   ///< ... in this many steps
  double support_distance_fraction = 0.3;  ///< pose support distance, fraction of delta
  double min_support_distance = 0.0;    ///< ... but at least this (length); 0 = one mean point spacing
  int coarse_support_samples = 40;      ///< template samples scoring each alignment while choosing
  double min_support = 0.1;             ///< a hypothesis needs this pose support
  std::vector<double> scales{1.0};      ///< instance scales searched (concentric spheres, Example 13)
  double kappa = 0.01;                  ///< s(p, c) = exp(-d / kappa) (Eqs. 3.4, 3.7, 3.9)
  bool sign_flips = true;               ///< compare descriptors under the 4 proper axis flips (false: the one canonical frame)
  double normal_weight = 2.0;           ///< weight of the normal moments in the descriptor distance; 0 = the moment signature alone
  double tol_root = 0.0;                ///< starting tol_root of every template; 0 = each template's calibrated value
  double tol_ring = 0.0;                ///< starting tol_ring; 0 = calibrated
  double tolerance_step = 0.05;         ///< tolerances drop by this share per step
  double tried_fraction = 0.5;          ///< a step comes when this share of the active points was tried without a match
  double tried_radius_fraction = 0.5;   ///< points within this fraction of the smallest delta of a seed count as tried with it
  double tolerance_floor = 0.8;         ///< the search stops when the tolerances fall below this share of their start
  std::int32_t idle_steps = 1;          ///< ... or after this many steps in a row that found nothing; 0 = only at the floor (as with structure.estimate_scale)
  std::int32_t seeds_per_batch = 128;   ///< seeds searched in parallel before their hypotheses are tried in order
  std::int32_t min_active_points = 0;   ///< stop with fewer points left; 0 = what the smallest template would show
  std::int32_t max_objects = 0;         ///< stop after this many objects; 0 = no limit
  double repeat_distance_fraction = 0.05;  ///< a hypothesis starting this near (fraction of the diameter) a failed one is skipped; 0 = try all
  double repeat_angle_degrees = 10.0;   ///< ... and turned less than this from it
  double octree_leaf_deltas = 2.0;      ///< seed octree leaves span this many smallest deltas (Fig. 19)
};

/// The hypothesis search's options for a run: the search stage's, with alpha from the
/// template analysis (one support angle for template and cloud patches, Eq. 3.1).
HypothesisOptions hypothesis_options(const ReconstructOptions& options);

/// The seed rounds, the queue of hypotheses still to try, and the tolerance schedule.
class SeedSearch {
 public:
  /// start: each template's starting tolerances.
  SeedSearch(std::vector<Tolerances> start, const SearchStageOptions& options, std::uint64_t seed, std::size_t models);

  /// Each template's tolerances in force (start x the schedule's factor).
  std::vector<Tolerances> current() const;
  const std::vector<Tolerances>& start() const { return start_; }
  double factor() const { return factor_; }
  /// Whether the tolerances fell below the floor, or idle_steps steps in a row found nothing.
  bool exhausted() const { return exhausted_; }
  /// Why the schedule ended ("" while it runs).
  const char* end_reason() const;
  /// Whether the step rule fires: more than tried_fraction of the active points were tried.
  bool should_step(const SeedOctree& octree) const;
  /// Relaxes the tolerances one step; every active point becomes untried, the queue empties.
  void step(SeedOctree& octree, ReconstructStats& stats);
  /// The next up to seeds_per_batch seeds of the current round (the active ones among them),
  /// starting a new round when it is used up. False when a new round came out empty: every
  /// active point was tried.
  bool next_seeds(SeedOctree& octree, Indices& seeds);

  void queue(std::vector<std::vector<Hypothesis>> found, ReconstructStats& stats);
  void requeue_front(const Hypothesis& h) { pending_.push_front(h); }
  bool has_pending() const { return !pending_.empty(); }
  /// Up to seeds_per_batch pending hypotheses whose seed is still active and that do not
  /// repeat a failure (counted in stats.repeats), in queue order.
  std::vector<Hypothesis> next_pending(const SeedOctree& octree, const std::vector<TemplateModel>& models, ReconstructStats& stats);
  /// A patch hypothesis failed: later ones starting at the same pose are skipped.
  void failed(const Hypothesis& h);
  /// A hypothesis whose walk and verification ran from start (its pose after the coarse ICP)
  /// failed: later ones whose coarse ICP lands at the same pose skip the walk.
  void failed_from(const Hypothesis& h, const Similarity& start);
  /// Whether a start reached from h repeats a failed one (failed_from since the cloud changed).
  bool repeats_failed_start(const Hypothesis& h, const Similarity& start, const std::vector<TemplateModel>& models) const;
  /// Whether two poses of model m (at scale) start at the same place: box middles within
  /// repeat_distance_fraction of the diameter and rotations within repeat_angle_degrees.
  bool same_start(const TemplateModel& m, double scale, const Similarity& a, const Similarity& b) const;
  /// The cloud changed (an object was kept): a failed start may pass now.
  void cloud_changed();

 private:
  bool repeats_failure(const Hypothesis& h, const std::vector<TemplateModel>& models) const;

  std::vector<Tolerances> start_;
  SearchStageOptions o_;
  std::uint64_t seed_;
  double factor_ = 1.0;
  bool exhausted_ = false;
  std::int32_t idle_ = 0;  // steps since the cloud last changed
  Indices round_;
  std::size_t round_pos_ = 0;
  std::uint64_t round_counter_ = 0;
  std::deque<Hypothesis> pending_;
  std::vector<std::vector<Hypothesis>> failed_starts_;  // per template, since the cloud last changed
  std::vector<std::vector<Similarity>> failed_poses_;    // per template: failed starts after the coarse ICP, since then
};

}  // namespace infermod
