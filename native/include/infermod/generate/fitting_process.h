#pragma once
// The fitting process of Algorithm 5 (Ch. IV B.4.a) on the net of Fig. 40: start at the first
// anchor, fire, clean up after each firing (Algorithms 8 and 9), seed trial tokens when stuck,
// until every needed fitting is done. It decides which fittings happen and in which order;
// placing the patches is the caller's (on_fit).
#include <cstdint>
#include <functional>
#include <set>
#include <tuple>
#include <vector>

#include "infermod/base/progress.h"
#include "infermod/generate/fitting_net.h"

namespace infermod {

/// FindStartingNode: the anchor node with the least coordinate along the primary axis (the
/// first such node on a tie); -1 when the graph has no anchor.
std::int32_t find_starting_node(const FittingGraph& graph);

/// Algorithm 5 one step at a time, on a freshly built net (empty marking).
class FittingProcess {
 public:
  explicit FittingProcess(FittingNet& net);

  /// Lines 1-2: FindStartingNode, AddStartingTokenToNode (a match token, outside every
  /// repetition and part, straight into the node's fit-ready place). Throws Error when the
  /// graph has no anchor.
  void start();
  /// Lines 5-11 once. FirePetriNet; PerformPostFireCleanup: a redirected repetition token goes
  /// to the fit-ready place of the first repeat node entered (Algorithm 8); a token entering an
  /// interchange region, on the region's first entry in its repetition, becomes a token at the
  /// counterpart node in the part picked for the region (Algorithm 9), later entries are
  /// discarded; spent tokens are removed. When nothing fired, SearchNewPetriFitting: the open
  /// fitting with the most supporting tokens in its matching place (ties: nearest the curve's
  /// start in construction space, then the first visited) gets trial tokens up to its
  /// validation weight. Returns the fittings done by the firing, in firing order.
  std::vector<Fitting> step();
  /// CheckIfFittingProcessFinished: every needed fitting is done.
  bool finished() const { return net_.fitted_count() >= net_.needed_count(); }

  std::int32_t steps() const { return steps_; }
  std::int32_t trial_seeds() const { return trial_seeds_; }

 private:
  void perform_post_fire_cleanup();
  void search_new_petri_fitting();
  bool redirect_to_repeat_entry(Token& token) const;
  bool start_part_fitting(std::int32_t node, Token& token);
  std::int32_t supporting_tokens(const Fitting& fitting) const;
  double construction_position(const Fitting& fitting) const;

  FittingNet& net_;
  const FittingState& state_;
  std::int32_t first_repeat_ = -1;  ///< re-entry fallback when the region was never entered from the head
  std::set<std::tuple<std::int32_t, std::int32_t, std::int32_t>> started_;  ///< (set, region, repetition) begun
  std::int32_t steps_ = 0, trial_seeds_ = 0;
};

struct FittingProcessOptions {
  /// Progress reports go from progress_begin (nothing fitted) to progress_end (all fitted).
  double progress_begin = 0.0, progress_end = 1.0;
};

struct FittingProcessResult {
  std::vector<Fitting> fittings;  ///< every fitting done, in firing order
  std::int32_t steps = 0;         ///< firings of the whole net
  std::int32_t trial_seeds = 0;   ///< times nothing fired and trial tokens were seeded
};

/// Algorithm 5 to the end: start, then step until finished; on_fit is called for every fitting
/// as its transition fires. Throws Error when the graph has no anchor or the loop takes more
/// than 4 steps per needed fitting (plus 100) without finishing; Cancelled via progress.
FittingProcessResult run_fitting_process(FittingNet& net, const std::function<void(const Fitting&)>& on_fit = {},
                                         const FittingProcessOptions& options = {}, Progress& progress = no_progress());

}  // namespace infermod
