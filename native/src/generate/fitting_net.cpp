#include "infermod/generate/fitting_net.h"

#include <algorithm>
#include <optional>
#include <string>
#include <tuple>

#include "infermod/base/error.h"

namespace infermod {

namespace {

/// Packing of a token's color (repetition, slot) and of a fitting (node, color) into one integer:
/// the engine's color key is an integer, and the fitting sets are hashed by it. Repetitions and
/// slots stay far below 2^20 and nodes below 2^23; the order of the packed values is the
/// lexicographic order of (node, repetition, slot), so bindings are tried by ascending color.
constexpr int kColorSlotBits = 20;
constexpr int kFittingNodeShift = 40;

/// A fitting transition fires before any validation in a step, so a fitting is recorded before
/// a duplicate validation of the same color is considered (App. C: conflicts by priority).
constexpr int kValidatePriority = 0;
constexpr int kFitPriority = 1;

std::int64_t color_key(std::int32_t rep, std::int32_t slot) {
  return (static_cast<std::int64_t>(rep + 1) << kColorSlotBits) | static_cast<std::int64_t>(slot + 1);
}
std::int64_t fitting_key(std::int32_t node, std::int32_t rep, std::int32_t slot) {
  return (static_cast<std::int64_t>(node) << kFittingNodeShift) | color_key(rep, slot);
}

/// Iterations a region is fitted in: every repetition inside the repeat region, once (-1) in
/// the head and tail (Algorithm 8).
std::vector<std::int32_t> iterations_of(AxisRegion region, const RepetitionPlan& plan) {
  if (region != AxisRegion::Repeat || plan.count <= 0) return {-1};
  std::vector<std::int32_t> reps;
  for (std::int32_t r = 0; r < plan.count; ++r) reps.push_back(r);
  return reps;
}

void check_graph(const FittingGraph& g, const RepetitionPlan& plan) {
  const auto n = static_cast<std::int32_t>(g.nodes.size());
  INFERMOD_CHECK(n < (1 << (63 - kFittingNodeShift)) && plan.count < (1 << kColorSlotBits) - 1,
                 "fitting net: " << n << " nodes and " << plan.count << " repetitions are too many to pack");
  for (const auto& regions : g.slot_regions)
    INFERMOD_CHECK(regions.size() < (std::size_t{1} << kColorSlotBits) - 1,
                   "fitting net: " << regions.size() << " interchange regions in one set are too many to pack");
  INFERMOD_CHECK(g.adjacency.size() == g.nodes.size(),
                 "fitting net: " << g.adjacency.size() << " adjacency lists for " << n << " nodes");
  for (std::int32_t i = 0; i < n; ++i) {
    for (const auto j : g.adjacency[i])
      INFERMOD_CHECK(j >= 0 && j < n && j != i, "fitting net: node " << i << " has neighbor " << j);
    const FittingNode& node = g.nodes[i];
    if (node.set < 0) continue;
    INFERMOD_CHECK(
        node.set < static_cast<std::int32_t>(g.slot_regions.size()),
        "fitting net: node " << i << " is in interchange set " << node.set << " of " << g.slot_regions.size());
    const auto parts = g.slot_regions[node.set].size();
    INFERMOD_CHECK(node.part >= 0 && node.part < static_cast<std::int32_t>(parts) && node.slots.size() == parts &&
                       node.counterparts.size() == parts,
                   "fitting net: node " << i << " of part " << node.part << " needs a placement and a counterpart for "
                                        << "each of the " << parts << " parts of its set");
  }
}

/// The needed fittings per node, in the order the net's users visit them, and the interchange
/// picks made on the way.
void list_fittings(const FittingGraph& g, const RepetitionPlan& plan, std::uint64_t seed, FittingNet& fn) {
  const auto n = static_cast<std::int32_t>(g.nodes.size());
  for (std::int32_t i = 0; i < n; ++i)
    if (g.nodes[i].set < 0)
      for (const auto r : iterations_of(g.nodes[i].region, plan)) fn.nodes[i].fittings.push_back({i, r, -1});
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(g.slot_regions.size()); ++s) {
    const auto parts = static_cast<std::int32_t>(g.slot_regions[s].size());
    for (std::int32_t k = 0; k < parts; ++k)
      for (const auto r : iterations_of(g.slot_regions[s][k], plan)) {
        const auto c = interchange_choice(seed, s, k, r, parts);
        fn.picks.push_back({s, k, r, c});
        for (std::int32_t i = 0; i < n; ++i)
          if (g.nodes[i].set == s && g.nodes[i].part == c) fn.nodes[i].fittings.push_back({i, r, k});
      }
  }
  for (const auto& elements : fn.nodes)
    for (const auto& f : elements.fittings) fn.state->needed.insert(fitting_key(f.node, f.repetition, f.slot));
}

/// The token fitting node i hands to neighbor j (Fig. 40's post-condition), after Algorithm 9's
/// rule at an interchange boundary and Algorithm 8's at the repeat region's; none when dropped.
std::optional<Token> token_for_neighbor(FittingState& st, std::int32_t i, std::int32_t j, Token t) {
  const FittingNode& from = st.graph.nodes[i];
  const FittingNode& to = st.graph.nodes[j];
  t.from = i;
  t.node = j;
  t.state = TokenState::Match;
  t.crossing = TokenCrossing::None;
  const AxisRegion ri = placement(from, t.slot).region;
  const auto im = interchange_crossing(from.set, from.part, to.set, to.part, t);
  if (im == InterchangeMove::Drop) return std::nullopt;
  // A token entering a part is about the region it enters, not yet about a placed part.
  const AxisRegion rj = im == InterchangeMove::Enter ? to.region : placement(to, t.slot).region;
  const bool entering = ri == AxisRegion::Head && rj == AxisRegion::Repeat;
  const auto rm = repetition_crossing(st.plan, ri, rj, t);
  if (rm == RepetitionMove::Drop) return std::nullopt;
  if (rm == RepetitionMove::Redirect) {
    t.slot = -1;
    t.choice = -1;
    t.crossing = TokenCrossing::ExitRepeat;
  } else if (entering && st.marked_first < 0 && to.set < 0) {
    st.marked_first = j;  // Algorithm 8, IsFirstTimeRepRegionEntered
  }
  return t;
}

void add_node_transitions(FittingNet& fn, std::int32_t i, int support_required) {
  FittingState* st = fn.state.get();
  NodeElements& e = fn.nodes[i];
  const auto& neighbors = st->graph.adjacency[i];
  e.support = std::max(1, std::min<int>(support_required, static_cast<int>(neighbors.size())));
  const auto key = [](const Token& t) { return color_key(t.repetition, t.slot); };
  const auto open = [st, i](const PetriNet::Binding& b) { return st->is_open(i, b.front()); };
  // Validation: enough matching (or trial) tokens of one color for a fitting still to be done.
  e.validate = fn.net.add_transition("validate " + std::to_string(i), kValidatePriority, open, key);
  fn.net.add_input(e.validate, e.match, e.support);
  fn.net.add_output(e.validate, e.ready, [i](const PetriNet::Binding& b) {
    Token t = b.front();
    t.node = i;
    const bool all_match = std::all_of(b.begin(), b.end(), [](const Token& x) { return x.state == TokenState::Match; });
    t.state = all_match ? TokenState::Match : TokenState::Trial;
    return std::optional<Token>(t);
  });
  // Fitting: records the fitting, then gives every neighbor a matching token.
  e.fit =
      fn.net.add_transition("fit " + std::to_string(i), kFitPriority, open, key, [st, i](const PetriNet::Binding& b) {
        const Token& t = b.front();
        st->fitted.insert(fitting_key(i, t.repetition, t.slot));
      });
  fn.net.add_input(e.fit, e.ready, 1);
  for (const auto j : neighbors)
    fn.net.add_output(e.fit, fn.nodes[j].match,
                      [st, i, j](const PetriNet::Binding& b) { return token_for_neighbor(*st, i, j, b.front()); });
}

}  // namespace

bool operator<(const Fitting& a, const Fitting& b) {
  return std::tie(a.node, a.repetition, a.slot) < std::tie(b.node, b.repetition, b.slot);
}
bool operator==(const Fitting& a, const Fitting& b) {
  return a.node == b.node && a.repetition == b.repetition && a.slot == b.slot;
}

SlotPlacement placement(const FittingNode& node, std::int32_t slot) {
  if (slot < 0 || node.set < 0) return {node.axial, node.region};
  return node.slots[static_cast<std::size_t>(slot)];
}

bool FittingNet::is_needed(const Fitting& f) const {
  return state->needed.count(fitting_key(f.node, f.repetition, f.slot)) > 0;
}
bool FittingNet::is_fitted(const Fitting& f) const {
  return state->fitted.count(fitting_key(f.node, f.repetition, f.slot)) > 0;
}
bool FittingState::is_open(std::int32_t node, const Token& t) const {
  const auto k = fitting_key(node, t.repetition, t.slot);
  return t.state != TokenState::Invalid && needed.count(k) && !fitted.count(k);
}

FittingNet build_fitting_net(const FittingGraph& graph, const RepetitionPlan& plan, const FittingNetOptions& options) {
  INFERMOD_CHECK(options.support_required >= 1, "fitting net: support_required must be >= 1");
  check_graph(graph, plan);
  FittingNet fn;
  fn.state = std::make_unique<FittingState>();
  fn.state->graph = graph;
  fn.state->plan = plan;
  fn.state->seed = options.seed;
  const auto n = static_cast<std::int32_t>(graph.nodes.size());
  fn.nodes.resize(graph.nodes.size());
  list_fittings(graph, plan, options.seed, fn);
  for (std::int32_t i = 0; i < n; ++i) {
    fn.nodes[i].match = fn.net.add_place("match " + std::to_string(i));
    fn.nodes[i].ready = fn.net.add_place("ready " + std::to_string(i));
    fn.place_node.insert(fn.place_node.end(), {i, i});
  }
  for (std::int32_t i = 0; i < n; ++i) {
    add_node_transitions(fn, i, options.support_required);
    fn.transition_node.insert(fn.transition_node.end(), {i, i});
  }
  return fn;
}

}  // namespace infermod
