#pragma once
// Progress reporting and cancellation for long operations. The binding connects this to a
// Python callback (Blender's progress bar and Esc), the CLI to a terminal line.
#include <string>

namespace infermod {

class Progress {
 public:
  virtual ~Progress() = default;
  /// fraction in [0, 1] of the current operation; message names the stage. Called only from
  /// the thread that started the operation.
  virtual void report(double fraction, const std::string& message) { (void)fraction; (void)message; }
  /// Polled between chunks of work; when it returns true the operation throws Cancelled.
  virtual bool cancelled() { return false; }

  /// report() then throw Cancelled if cancelled(): the usual call between chunks of work.
  void step(double fraction, const std::string& message);
};

/// A Progress that reports nothing and never cancels.
Progress& no_progress();

}  // namespace infermod
