#pragma once
// How many threads the core's parallel loops (TBB) may use: the CLI's --threads and the
// INFERMOD_THREADS environment variable, for reproducing a run or sharing a machine. Results do
// not depend on it (tests/python/test_threads.py checks byte for byte).
#include <memory>

namespace infermod {

/// Limits the core to at most threads worker threads while the object lives (TBB's
/// global_control; with several alive, the smallest wins). threads == 0: no limit. Throws
/// Error for threads < 0.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// INFERMOD_THREADS as a thread count; 0 when it is unset or empty. Throws Error naming the
/// variable when it is anything but a whole number >= 1.
int threads_from_environment();

}  // namespace infermod
