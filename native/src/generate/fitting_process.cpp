#include "infermod/generate/fitting_process.h"

#include <algorithm>

#include "infermod/base/error.h"

namespace infermod {

namespace {

/// Step budget: a stuck step seeds trial tokens that validate and fit a patch within the next
/// two steps, so a run that progresses needs well under 4 steps per fitting; the slack covers
/// the start-up of very small nets. Beyond that the net is looping.
constexpr std::size_t kStepsPerFitting = 4;
constexpr std::size_t kStepSlack = 100;
/// Steps between progress reports: each report may call back into Python or the terminal.
constexpr std::int32_t kStepsPerReport = 16;

/// Where redirected tokens re-enter when the repeat region was never entered from the head
/// side: the repeat node outside every part with the least axial coordinate.
std::int32_t first_repeat_node(const FittingGraph& g) {
  std::int32_t first = -1;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(g.nodes.size()); ++i) {
    const FittingNode& n = g.nodes[i];
    if (n.set < 0 && n.region == AxisRegion::Repeat && (first < 0 || n.axial < g.nodes[first].axial)) first = i;
  }
  return first;
}

}  // namespace

std::int32_t find_starting_node(const FittingGraph& g) {
  std::int32_t start = -1;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(g.nodes.size()); ++i)
    if (g.nodes[i].anchor && (start < 0 || g.nodes[i].axial < g.nodes[start].axial)) start = i;
  return start;
}

FittingProcess::FittingProcess(FittingNet& net)
    : net_(net), state_(*net.state), first_repeat_(first_repeat_node(net.state->graph)) {}

void FittingProcess::start() {
  const std::int32_t node = find_starting_node(state_.graph);
  INFERMOD_CHECK(node >= 0, "fitting: the patch graph has no anchor node to start from");
  Token t;
  t.node = node;
  t.offset = state_.plan.offset(state_.graph.nodes[node].region, -1);
  net_.net.put(net_.nodes[node].ready, t);
}

std::vector<Fitting> FittingProcess::step() {
  const auto fired = net_.net.step();
  ++steps_;
  std::vector<Fitting> done;
  for (const auto& firing : fired) {
    const std::int32_t node = net_.transition_node[firing.transition];
    if (firing.transition != net_.nodes[node].fit) continue;
    const Token& t = firing.binding.front();
    done.push_back({node, t.repetition, t.slot});
  }
  perform_post_fire_cleanup();
  if (fired.empty() && !finished()) search_new_petri_fitting();
  return done;
}

void FittingProcess::perform_post_fire_cleanup() {
  std::vector<Token> to_ready;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(net_.nodes.size()); ++i) {
    auto& tokens = net_.net.mutable_tokens(net_.nodes[i].match);
    std::vector<Token> kept;
    for (Token t : tokens) {
      if (t.crossing == TokenCrossing::ExitRepeat) {
        if (redirect_to_repeat_entry(t)) to_ready.push_back(t);
      } else if (t.crossing == TokenCrossing::EnterInterchange) {
        if (start_part_fitting(i, t)) to_ready.push_back(t);
      } else if (state_.is_open(i, t)) {
        kept.push_back(t);
      }
    }
    tokens = std::move(kept);
    auto& ready = net_.net.mutable_tokens(net_.nodes[i].ready);
    ready.erase(std::remove_if(ready.begin(), ready.end(), [&](const Token& t) { return !state_.is_open(i, t); }),
                ready.end());
  }
  // Relocated tokens skip validation: their fitting was validated where they came from.
  for (const Token& t : to_ready) net_.net.put(net_.nodes[t.node].ready, t);
}

/// Algorithm 8, lines 14-20: another repetition is needed, so the token (its iteration already
/// advanced by the arc) re-enters at the first marked node.
bool FittingProcess::redirect_to_repeat_entry(Token& t) const {
  const std::int32_t target = state_.marked_first >= 0 ? state_.marked_first : first_repeat_;
  if (target < 0) return false;
  t.crossing = TokenCrossing::None;
  t.node = target;
  return state_.is_open(target, t);
}

/// Algorithm 9, lines 5-15, for a token that entered region t.slot at node i: on the region's
/// first entry in the token's repetition it moves to i's counterpart in the part picked for the
/// region; otherwise the part is already under way and the token is discarded.
bool FittingProcess::start_part_fitting(std::int32_t i, Token& t) {
  const FittingNode& node = state_.graph.nodes[i];
  const std::int32_t s = node.set, k = t.slot;
  if (!started_.insert({s, k, t.repetition}).second) return false;
  const auto parts = static_cast<std::int32_t>(state_.graph.slot_regions[s].size());
  const std::int32_t c = interchange_choice(state_.seed, s, k, t.repetition, parts);
  const std::int32_t target = node.counterparts[c];
  t.crossing = TokenCrossing::None;
  t.choice = c;
  t.node = target;
  return target >= 0 && state_.is_open(target, t);
}

void FittingProcess::search_new_petri_fitting() {
  const Fitting* best = nullptr;
  std::int32_t best_support = -1;
  double best_position = 0;
  for (const NodeElements& elements : net_.nodes)
    for (const Fitting& f : elements.fittings) {
      if (net_.is_fitted(f)) continue;
      const std::int32_t support = supporting_tokens(f);
      const double position = construction_position(f);
      if (support > best_support || (support == best_support && position < best_position))
        best = &f, best_support = support, best_position = position;
    }
  if (!best) return;
  const FittingNode& node = state_.graph.nodes[best->node];
  Token t;
  t.state = TokenState::Trial;
  t.node = best->node;
  t.repetition = best->repetition;
  t.slot = best->slot;
  t.choice = t.slot >= 0 ? node.part : -1;
  t.offset = state_.plan.offset(placement(node, t.slot).region, t.repetition);
  if (t.slot >= 0) started_.insert({node.set, t.slot, t.repetition});
  for (std::int32_t k = best_support; k < net_.nodes[best->node].support; ++k)
    net_.net.put(net_.nodes[best->node].match, t);
  ++trial_seeds_;
}

std::int32_t FittingProcess::supporting_tokens(const Fitting& f) const {
  std::int32_t support = 0;
  for (const Token& t : net_.net.tokens(net_.nodes[f.node].match))
    if (t.repetition == f.repetition && t.slot == f.slot && t.state != TokenState::Invalid) ++support;
  return support;
}

/// The fitting's coordinate along the axis in construction space (before the stretch).
double FittingProcess::construction_position(const Fitting& f) const {
  const SlotPlacement p = placement(state_.graph.nodes[f.node], f.slot);
  return p.axial + state_.plan.offset(p.region, f.repetition);
}

FittingProcessResult run_fitting_process(FittingNet& net, const std::function<void(const Fitting&)>& on_fit,
                                         const FittingProcessOptions& options, Progress& progress) {
  FittingProcess process(net);
  process.start();
  FittingProcessResult res;
  const std::size_t needed = net.needed_count();
  const std::size_t limit = kStepsPerFitting * needed + kStepSlack;
  while (!process.finished()) {
    INFERMOD_CHECK(static_cast<std::size_t>(process.steps()) < limit,
                   "generate: the fitting did not finish in " << limit << " Petri net steps (" << net.fitted_count()
                                                              << " of " << needed << " fitted)");
    for (const Fitting& f : process.step()) {
      res.fittings.push_back(f);
      if (on_fit) on_fit(f);
    }
    if (process.steps() % kStepsPerReport == 0)
      progress.step(options.progress_begin + (options.progress_end - options.progress_begin) *
                                                 static_cast<double>(net.fitted_count()) / static_cast<double>(needed),
                    "generate: fitting patches");
  }
  res.steps = process.steps();
  res.trial_seeds = process.trial_seeds();
  return res;
}

}  // namespace infermod
