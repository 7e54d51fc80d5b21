#include "infermod/base/deadline_progress.h"

#include <cmath>

#include "infermod/base/error.h"

namespace infermod {

Deadline deadline_after(double seconds) {
  INFERMOD_CHECK(std::isfinite(seconds) && seconds >= 0.0, "the time limit must be a number of seconds >= 0 (0 = none), got " << seconds);
  if (seconds == 0.0) return std::nullopt;
  return std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
}

DeadlineProgress::DeadlineProgress(Progress& inner, Deadline deadline) : inner_(inner), deadline_(deadline) {}

void DeadlineProgress::report(double fraction, const std::string& message) {
  last_message_ = message;
  inner_.report(fraction, message);
}

bool DeadlineProgress::cancelled() {
  if (inner_.cancelled()) return true;
  if (deadline_ && std::chrono::steady_clock::now() >= *deadline_) expired_ = true;
  return expired_;
}

}  // namespace infermod
