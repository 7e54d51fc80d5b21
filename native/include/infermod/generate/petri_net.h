#pragma once
// A small colored Petri net engine (dissertation App. C; Peterson's formulation): places hold
// colored tokens, transitions consume tokens through input arcs and produce tokens through
// output arcs, guards look at the colors of the tokens a transition would consume. Used by
// fitting_net.h for the net of Fig. 40 that drives the patch fitting of Algorithm 5, but
// general: nothing in here knows about patches.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace infermod {

/// Status a token carries (Ch. IV B.4.a): a real match, a trial seeded when the net is stuck,
/// or invalid (kept for bookkeeping, never enables a transition of the fitting net).
enum class TokenState : std::uint8_t { Match = 0, Trial = 1, Invalid = 2 };

/// What a token is doing at a region boundary; set by output arcs, read by the post-fire
/// clean-up of the fitting process (Algorithms 8 and 9). None for ordinary tokens.
enum class TokenCrossing : std::uint8_t { None = 0, ExitRepeat = 1, EnterInterchange = 2 };

/// The color of a token: every value the fitting net needs (Ch. IV B.4.a). Generic users of
/// the engine may use the fields as they like (value is a free integer).
struct Token {
  TokenState state = TokenState::Match;
  TokenCrossing crossing = TokenCrossing::None;
  std::int32_t node = -1;        ///< graph node the token is about (-1: none)
  std::int32_t from = -1;        ///< node whose fitting produced the token (-1: seeded)
  std::int32_t repetition = -1;  ///< repetition iteration; -1 = outside any repetition (anchor)
  std::int32_t slot = -1;        ///< interchange region being filled (-1: none)
  std::int32_t choice = -1;      ///< part chosen for that region (-1: none)
  double offset = 0.0;           ///< axial offset carried by repetition (template length units)
  std::int64_t value = 0;        ///< free payload for other nets (e.g. App. C examples)
};

/// Colored Petri net with step semantics: every step fires every transition enabled in the
/// marking at the start of the step. Conflicts (two transitions wanting the same token) are
/// resolved deterministically: transitions are visited by descending priority, then by id,
/// and each binds only tokens not already taken in this step. Tokens produced in a step become
/// visible in the next one (the step is atomic, App. C).
class PetriNet {
 public:
  /// All tokens bound by one transition firing, input arc by input arc (weight tokens each).
  using Binding = std::vector<Token>;
  /// Guard on a candidate binding: true lets the transition fire with it.
  using Guard = std::function<bool(const Binding&)>;
  /// Color key: when set, all tokens of one binding must have the same key; bindings are
  /// tried for increasing key values.
  using Key = std::function<std::int64_t(const Token&)>;
  /// Arc expression of an output arc: the token to put into the place, or none.
  using ArcExpression = std::function<std::optional<Token>(const Binding&)>;
  /// Called once per firing, before the output tokens are produced.
  using Action = std::function<void(const Binding&)>;

  std::int32_t add_place(std::string name);
  /// priority: higher fires first in a conflict. Returns the transition id.
  std::int32_t add_transition(std::string name, int priority = 0, Guard guard = {}, Key key = {}, Action action = {});
  /// Input arc: the transition consumes weight (>= 1) tokens from place.
  void add_input(std::int32_t transition, std::int32_t place, int weight = 1);
  /// Output arc: the transition puts expression(binding) into place (default: a copy of the
  /// first bound token, or a default Token when the transition has no input).
  void add_output(std::int32_t transition, std::int32_t place, ArcExpression expression = {});

  /// Puts a token into a place.
  void put(std::int32_t place, const Token& token);
  /// Tokens in a place, oldest first.
  const std::vector<Token>& tokens(std::int32_t place) const;
  std::vector<Token>& mutable_tokens(std::int32_t place);
  /// Finds the binding the transition would fire with in the current marking (no change).
  std::optional<Binding> enabled(std::int32_t transition) const;

  /// One end of an arc: the place and the arc's weight (1 for output arcs).
  struct ArcEnd {
    std::int32_t place;
    int weight;
  };
  /// A transition's input and output arcs, in the order added, and its priority.
  std::vector<ArcEnd> inputs(std::int32_t transition) const;
  std::vector<ArcEnd> outputs(std::int32_t transition) const;
  int priority(std::int32_t transition) const;

  struct Firing {
    std::int32_t transition;
    Binding binding;
  };
  /// One atomic step: fires all enabled transitions (conflicts by priority), returns what fired.
  std::vector<Firing> step();

  std::int32_t place_count() const { return static_cast<std::int32_t>(places_.size()); }
  std::int32_t transition_count() const { return static_cast<std::int32_t>(transitions_.size()); }
  const std::string& place_name(std::int32_t p) const;
  const std::string& transition_name(std::int32_t t) const;
  /// Number of tokens over all places.
  std::size_t marking_size() const;

 private:
  struct Place {
    std::string name;
    std::vector<Token> tokens;
  };
  struct Arc {
    std::int32_t place;
    int weight;
    ArcExpression expression;
  };
  struct Transition {
    std::string name;
    int priority;
    Guard guard;
    Key key;
    Action action;
    std::vector<Arc> inputs, outputs;
  };
  /// Binding search over the tokens not yet taken (taken[place][i]); fills chosen indices.
  bool find_binding(const Transition& t, const std::vector<std::vector<char>>& taken, Binding& binding,
                    std::vector<std::vector<std::size_t>>& chosen) const;
  std::vector<Place> places_;
  std::vector<Transition> transitions_;
  std::vector<std::int32_t> order_;  ///< transitions by descending priority, then id
};

}  // namespace infermod
