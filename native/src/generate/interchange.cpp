#include "infermod/generate/interchange.h"

#include "infermod/base/error.h"

namespace infermod {

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
}  // namespace

std::int32_t interchange_choice(std::uint64_t seed, std::int32_t set, std::int32_t slot, std::int32_t rep,
                                std::int32_t part_count) {
  INFERMOD_CHECK(part_count >= 1, "interchange: a set needs at least one part");
  std::uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ static_cast<std::uint32_t>(set));
  h = splitmix64(h ^ static_cast<std::uint32_t>(slot));
  h = splitmix64(h ^ static_cast<std::uint32_t>(rep + 1));
  // Lemire's multiply-shift maps the top 32 bits uniformly enough onto [0, part_count).
  return static_cast<std::int32_t>(((h >> 32) * static_cast<std::uint64_t>(part_count)) >> 32);
}

InterchangeMove interchange_crossing(std::int32_t from_set, std::int32_t from_part, std::int32_t to_set,
                                     std::int32_t to_part, Token& tok) {
  (void)from_part;
  if (from_set < 0 && to_set < 0) {
    tok.slot = -1;
    tok.choice = -1;
    return InterchangeMove::Pass;
  }
  if (from_set >= 0 && to_set == from_set) {
    // Within the set: only the part being fitted (the token's choice) propagates.
    return to_part == tok.choice ? InterchangeMove::Pass : InterchangeMove::Drop;
  }
  if (from_set >= 0 && to_set < 0) return InterchangeMove::Drop;  // exit: discard
  // Entering a set (from outside or from another set).
  tok.slot = to_part;
  tok.choice = -1;
  tok.crossing = TokenCrossing::EnterInterchange;
  return InterchangeMove::Enter;
}

}  // namespace infermod
