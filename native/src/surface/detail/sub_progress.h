#pragma once
// Maps a stage's [0, 1] progress onto a slice [from, to] of its caller's progress.
#include "infermod/base/progress.h"

namespace infermod::detail {

class SubProgress : public Progress {
 public:
  SubProgress(Progress& parent, double from, double to) : parent_(parent), from_(from), to_(to) {}
  void report(double fraction, const std::string& message) override {
    parent_.report(from_ + (to_ - from_) * fraction, message);
  }
  bool cancelled() override { return parent_.cancelled(); }

 private:
  Progress& parent_;
  double from_, to_;
};

}  // namespace infermod::detail
