#pragma once
// Repetition (Algorithm 8, Ch. IV B.4.d): how many times the repeatable region is laid along the
// curve, and the token rule at the region's boundary.
#include <cstdint>

#include "infermod/generate/annotations.h"
#include "infermod/generate/petri_net.h"

namespace infermod {

/// The lengths along the template's primary axis (template units) and the plan derived from
/// the curve length L.
///
/// Rounding rule (documented in docs/generate.md): with head length a (anchors before the
/// region), repeat length l and tail length b, the count is
///     n = max(1, floor((L - a - b) / l + 1/2))      (round half up, at least one copy)
/// and the whole layout is stretched along the curve by s = L / (a + n l + b), so the object
/// starts at the curve's start and ends exactly at its end. Without a repeat region n = 0 and
/// s = L / (a + b). A curve shorter than the template (L < a + l + b) is an error.
struct RepetitionPlan {
  double head = 0.0, repeat = 0.0, tail = 0.0;  ///< a, l, b
  int count = 0;          ///< n, copies of the repeat region (0 without one)
  double stretch = 1.0;   ///< s
  /// Axial offset (template units) of a point in region for repetition iteration rep: head 0,
  /// repeat copy rep at rep * l, tail after the last copy at (n - 1) l.
  double offset(AxisRegion region, std::int32_t rep) const;
};

/// Plans the repetition for a curve of length curve_length. Throws Error when the curve is
/// shorter than one template or the lengths are invalid.
RepetitionPlan plan_repetition(double curve_length, double head, double repeat, double tail);

/// What happens to a token fitted in region `from` and passed to a neighbor in region `to`.
enum class RepetitionMove : std::uint8_t {
  Pass,      ///< the neighbor receives the (updated) token
  Redirect,  ///< another repetition is needed: the token re-enters at the region's first marked node
  Drop,      ///< the neighbor is reached from elsewhere (or not at all in this color)
};

/// Algorithm 8's rule, applied to a copy of the fitted token (repetition and offset updated in
/// place). Entering the region from the head starts iteration 0 (from the tail: the last, n-1);
/// inside the region the iteration is kept; leaving it towards the tail from iteration r < n-1
/// redirects with iteration r+1 (IsAnotherRepetitionNeeded), from n-1 passes with the counter
/// invalidated (-1) and the offset of the last copy kept; leaving towards the head passes only
/// from iteration 0 (offset reset to 0). Head and tail never touch directly (the region lies
/// between them along the axis): such tokens are dropped.
RepetitionMove repetition_crossing(const RepetitionPlan& plan, AxisRegion from, AxisRegion to, Token& token);

}  // namespace infermod
