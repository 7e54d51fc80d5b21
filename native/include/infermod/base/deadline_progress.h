#pragma once
// A wall-clock limit on a long operation. It rides on cancellation: the core already polls
// Progress::cancelled() between chunks of work, so those are the points where a run that has
// used its time stops, and the caller tells a run out of time from one the user cancelled.
#include <chrono>
#include <optional>
#include <string>

#include "infermod/base/progress.h"

namespace infermod {

using Deadline = std::optional<std::chrono::steady_clock::time_point>;

/// The deadline seconds from now; none for seconds == 0. Throws Error for a negative or
/// non-finite number of seconds.
Deadline deadline_after(double seconds);

/// Passes reports to inner and reports cancellation when inner does or once the deadline has
/// passed; expired() says which.
class DeadlineProgress : public Progress {
 public:
  DeadlineProgress(Progress& inner, Deadline deadline);
  void report(double fraction, const std::string& message) override;
  bool cancelled() override;
  /// True once cancelled() returned true because of the deadline, not because of inner.
  bool expired() const { return expired_; }
  /// The message of the last report: the stage the deadline stopped.
  const std::string& last_message() const { return last_message_; }

 private:
  Progress& inner_;
  Deadline deadline_;
  bool expired_ = false;
  std::string last_message_;
};

}  // namespace infermod
