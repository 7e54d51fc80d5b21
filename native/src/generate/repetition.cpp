#include "infermod/generate/repetition.h"

#include <algorithm>
#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

double RepetitionPlan::offset(AxisRegion region, std::int32_t rep) const {
  if (count == 0) return 0.0;
  switch (region) {
    case AxisRegion::Head: return 0.0;
    case AxisRegion::Repeat: return std::max(rep, 0) * repeat;
    case AxisRegion::Tail: return (count - 1) * repeat;
  }
  return 0.0;
}

namespace {
constexpr double kMaxCurveTemplateRatio = 10000.0;
}  // namespace

RepetitionPlan plan_repetition(double L, double head, double repeat, double tail) {
  INFERMOD_CHECK(std::isfinite(L) && L > 0, "repetition: the curve has no length");
  INFERMOD_CHECK(head >= 0 && repeat >= 0 && tail >= 0 && head + repeat + tail > 0,
                 "repetition: head, repeat and tail lengths must be >= 0 with a positive sum");
  RepetitionPlan p;
  p.head = head;
  p.repeat = repeat;
  p.tail = tail;
  const double template_length = head + repeat + tail;
  INFERMOD_CHECK(L >= template_length * (1 - 1e-9), "the curve (length " << L << ") is shorter than one template (length "
                                                       << template_length << " along its primary axis)");
  // Far longer, the template would be stretched or repeated into a line of samples (a 1e30 curve
  // failed deep in the meshing); a real chain of parts is far below this.
  INFERMOD_CHECK(L <= kMaxCurveTemplateRatio * template_length,
                 "the curve (length " << L << ") is " << L / template_length << " times as long as one template (length "
                                      << template_length << " along its primary axis); at most " << kMaxCurveTemplateRatio
                                      << " times is supported: shorten the curve or scale the template");
  if (repeat > 0) {
    p.count = std::max(1, static_cast<int>(std::floor((L - head - tail) / repeat + 0.5)));
    p.stretch = L / (head + p.count * repeat + tail);
  } else {
    p.count = 0;
    p.stretch = L / template_length;
  }
  return p;
}

RepetitionMove repetition_crossing(const RepetitionPlan& plan, AxisRegion from, AxisRegion to, Token& tok) {
  using R = AxisRegion;
  if (plan.count == 0 || from == to) return RepetitionMove::Pass;  // offset and iteration unchanged
  if (from == R::Head && to == R::Repeat) {
    tok.repetition = 0;  // first entry: the counter becomes valid
    tok.offset = plan.offset(R::Repeat, 0);
    return RepetitionMove::Pass;
  }
  if (from == R::Tail && to == R::Repeat) {
    tok.repetition = plan.count - 1;
    tok.offset = plan.offset(R::Repeat, tok.repetition);
    return RepetitionMove::Pass;
  }
  if (from == R::Repeat && to == R::Tail) {
    if (tok.repetition < plan.count - 1) {
      ++tok.repetition;
      tok.offset = plan.offset(R::Repeat, tok.repetition);
      tok.crossing = TokenCrossing::ExitRepeat;
      return RepetitionMove::Redirect;
    }
    tok.repetition = -1;  // invalidated: anchors after the region are fitted once
    tok.offset = plan.offset(R::Tail, -1);
    return RepetitionMove::Pass;
  }
  if (from == R::Repeat && to == R::Head) {
    if (tok.repetition != 0) return RepetitionMove::Drop;
    tok.repetition = -1;
    tok.offset = 0.0;  // regions before the repetition: offset reset
    return RepetitionMove::Pass;
  }
  return RepetitionMove::Drop;  // head <-> tail directly
}

}  // namespace infermod
