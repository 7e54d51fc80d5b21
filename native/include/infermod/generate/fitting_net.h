#pragma once
// The colored Petri net of Fig. 40 (Ch. IV B.2) built from a template's patch graph: per node a
// matching-status place, a fit-ready place, a validation and a fitting transition, joined along
// the graph's edges. Plain data in (labels, adjacency, repetition plan, interchange regions),
// the net and the maps back to nodes and fittings out; nothing here samples or maps geometry.
#include <cstdint>
#include <memory>
#include <unordered_set>
#include <vector>

#include "infermod/generate/annotations.h"
#include "infermod/generate/interchange.h"
#include "infermod/generate/petri_net.h"
#include "infermod/generate/repetition.h"

namespace infermod {

/// One fitting: node `node` placed for repetition iteration `repetition` (-1 outside the repeat
/// region) in interchange region `slot` (-1 outside every interchange part). A token's color
/// (repetition, slot) names the fitting it is for at the node whose places hold it.
struct Fitting {
  std::int32_t node = -1, repetition = -1, slot = -1;
};
/// Lexicographic by (node, repetition, slot).
bool operator<(const Fitting& a, const Fitting& b);
bool operator==(const Fitting& a, const Fitting& b);

/// Where a node of an interchange part lands when its part fills region `slot` of its set:
/// translated by the difference of the two parts' rim centers (Algorithm 9, GetTransformParams).
struct SlotPlacement {
  double axial = 0.0;                    ///< the node's coordinate along the primary axis there
  AxisRegion region = AxisRegion::Head;  ///< the axial region that coordinate lies in
};

/// A graph node (patch) as the net sees it: its labels and where it lies along the primary axis.
struct FittingNode {
  AxisRegion region = AxisRegion::Head;  ///< axial region of the node's own position
  std::int32_t set = -1, part = -1;      ///< interchange set and part (-1: none)
  bool anchor = true;                    ///< outside the repeat slab and every part (Ch. IV B.1)
  double axial = 0.0;                    ///< template-space coordinate along the primary axis
  /// Nodes of a part only, one entry per region (slot) of their set: where the node lands when
  /// its part fills that region.
  std::vector<SlotPlacement> slots;
  /// Nodes of a part only, one entry per part c of their set: the node of part c nearest this
  /// node's place carried into c (Algorithm 9, FindClosestNodeInRegion; -1 when c has none).
  std::vector<std::int32_t> counterparts;
};

/// The patch graph with its labels (Ch. IV B.1), all the net is built from.
struct FittingGraph {
  std::vector<FittingNode> nodes;
  std::vector<std::vector<std::int32_t>> adjacency;  ///< per node, its neighbors ascending (no self loops)
  /// Per interchange set, per region (a set has one region per part): the axial region of the
  /// region's center, which decides in which repetitions it is filled.
  std::vector<std::vector<AxisRegion>> slot_regions;
};

struct FittingNetOptions {
  /// Fitted neighbors a node needs before its validation fires (capped by its degree); >= 1.
  int support_required = 2;
  std::uint64_t seed = 1;  ///< interchange picks (interchange_choice)
};

/// One node's elements of Fig. 40 and the fittings it must receive.
struct NodeElements {
  std::int32_t match = -1, ready = -1;   ///< places: matching status, fit ready
  std::int32_t validate = -1, fit = -1;  ///< transitions
  int support = 1;                       ///< weight of the validation's input arc
  std::vector<Fitting> fittings;         ///< needed, in the order SearchNewPetriFitting visits them
};

/// What the net's guards, arc expressions and action share with the loop of Algorithm 5.
struct FittingState {
  FittingGraph graph;
  RepetitionPlan plan;
  std::uint64_t seed = 1;
  std::unordered_set<std::int64_t> needed, fitted;  ///< packed fittings (node, repetition, slot)
  std::int32_t marked_first = -1;                   ///< Algorithm 8: the first repeat node entered from the head
  /// A token at a node's places can still enable a transition: not invalid, for a fitting that
  /// is needed and not yet done (the "not already fit to that location" check of Ch. IV B.4.a).
  bool is_open(std::int32_t node, const Token& token) const;
};

/// The net of Fig. 40 with its maps back to nodes and fittings. Movable: the net's closures hold
/// the address of state, which lives behind a pointer.
struct FittingNet {
  PetriNet net;
  std::vector<NodeElements> nodes;                        ///< per graph node
  std::vector<std::int32_t> place_node, transition_node;  ///< the node each place / transition belongs to
  std::vector<InterchangePick> picks;  ///< the part placed in each (set, slot, repetition), in that order
  std::unique_ptr<FittingState> state;

  std::size_t needed_count() const { return state->needed.size(); }
  std::size_t fitted_count() const { return state->fitted.size(); }
  bool is_needed(const Fitting& f) const;
  bool is_fitted(const Fitting& f) const;
  bool is_open(std::int32_t node, const Token& token) const { return state->is_open(node, token); }
};

/// Where a node lands for a token of interchange region slot: its own place outside every
/// part (or for slot -1), the slot's placement inside one.
SlotPlacement placement(const FittingNode& node, std::int32_t slot);

/// Builds the net of Fig. 40 over graph: places "match i", "ready i" for every node, then per
/// node a validation transition "validate i" (input match i with weight min(support_required,
/// degree), at least 1; output ready i, a match token when all bound tokens are matches, else a
/// trial token) and a fitting transition "fit i" (input ready i; action: record the fitting;
/// one output arc per neighbor j into match j, whose expression applies Algorithm 9's rule and
/// then Algorithm 8's). Both guards ask is_open of the bound token, all bound tokens share one
/// color. The needed fittings: every node outside the parts once per iteration of its region
/// (every iteration in the repeat region, once elsewhere); for each interchange region and
/// iteration, the nodes of the part interchange_choice picks for it. The marking is empty.
/// Throws Error for an adjacency or slot table that does not match the nodes, or bad options.
FittingNet build_fitting_net(const FittingGraph& graph, const RepetitionPlan& plan,
                             const FittingNetOptions& options = {});

}  // namespace infermod
