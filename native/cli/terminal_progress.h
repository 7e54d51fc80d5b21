#pragma once
#include <chrono>
#include <string>

#include "infermod/base/progress.h"

namespace infermod::cli {

/// A one-line progress display on stderr, redrawn at most ten times a second; when stderr is
/// not a terminal (a pipe, a log file), a plain line at most every 2 seconds, flushed.
class TerminalProgress : public Progress {
 public:
  TerminalProgress();
  ~TerminalProgress() override;
  void report(double fraction, const std::string& message) override;

 private:
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

/// Wall-clock seconds since construction, for the per-stage timings verbs print.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace infermod::cli
