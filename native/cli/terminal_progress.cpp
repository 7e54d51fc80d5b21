#include "terminal_progress.h"

#include <unistd.h>

#include <cstdio>

namespace infermod::cli {

TerminalProgress::TerminalProgress() : enabled_(isatty(STDERR_FILENO) != 0) {}

TerminalProgress::~TerminalProgress() {
  if (enabled_ && drawn_) std::fprintf(stderr, "\r\033[K");
}

void TerminalProgress::report(double fraction, const std::string& message) {
  const auto now = std::chrono::steady_clock::now();
  if (!enabled_) {
    // A pipe or a log file gets whole lines, a few seconds apart: a run someone kills still
    // shows where it was, and a log of a long run stays short.
    if (drawn_ && now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    drawn_ = true;
    std::fprintf(stderr, "[%3d%%] %s\n", static_cast<int>(fraction * 100 + 0.5), message.c_str());
    std::fflush(stderr);
    return;
  }
  if (drawn_ && fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  drawn_ = true;
  const int width = 30;
  const int filled = static_cast<int>(fraction * width + 0.5);
  std::fprintf(stderr, "\r\033[K[%.*s%*s] %3d%% %s", filled, "##############################", width - filled, "",
               static_cast<int>(fraction * 100 + 0.5), message.c_str());
  std::fflush(stderr);
}

}  // namespace infermod::cli
