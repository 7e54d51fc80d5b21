#pragma once
// Interchange (Algorithm 9, Ch. IV B.4.e): one random part per interchangeable region and
// repetition, and the token rule at a part's boundary.
#include <cstdint>

#include "infermod/generate/petri_net.h"

namespace infermod {

/// One interchange pick: region `slot` of set `set` in repetition `repetition` got part `part`.
struct InterchangePick {
  std::int32_t set = -1, slot = -1, repetition = -1, part = -1;
};

/// The part placed in region `slot` of interchange set `set` in repetition iteration rep
/// (-1 outside a repetition): uniform over [0, part_count), from a hash (SplitMix64) of seed,
/// set, slot and rep. It depends on nothing else, so the pick does not depend on the order in
/// which the Petri net reaches the region. Throws Error for part_count < 1.
std::int32_t interchange_choice(std::uint64_t seed, std::int32_t set, std::int32_t slot, std::int32_t rep,
                                std::int32_t part_count);

enum class InterchangeMove : std::uint8_t {
  Pass,   ///< ordinary propagation (outside any set, or within the part being fitted)
  Enter,  ///< entering a region: the post-fire clean-up picks the part (first entry) or discards
  Drop,   ///< leaving a part, or reaching another part of the same set
};

/// Algorithm 9's rule for a token fitted at a node of (from_set, from_part) passed to a node of
/// (to_set, to_part) (-1: not in a set). The token's slot/choice describe the part being fitted.
/// Entering a set marks the token (crossing EnterInterchange, slot = to_part, choice unset);
/// inside the chosen part it passes; every exit is discarded.
InterchangeMove interchange_crossing(std::int32_t from_set, std::int32_t from_part, std::int32_t to_set,
                                     std::int32_t to_part, Token& token);

}  // namespace infermod
