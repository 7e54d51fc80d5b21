#include "infermod/base/thread_limit.h"

#include <tbb/global_control.h>

#include <charconv>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "infermod/base/error.h"

namespace infermod {

struct ThreadLimit::Impl {
  std::optional<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
  INFERMOD_CHECK(threads >= 0, "the thread count must be >= 1 (0 = as many as the machine has), got " << threads);
  if (threads > 0) impl_->control.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
}

ThreadLimit::~ThreadLimit() = default;

int threads_from_environment() {
  const char* text = std::getenv("INFERMOD_THREADS");
  if (text == nullptr || *text == '\0') return 0;
  int threads = 0;
  const char* end = text + std::strlen(text);
  const auto r = std::from_chars(text, end, threads);
  INFERMOD_CHECK(r.ec == std::errc() && r.ptr == end && threads >= 1,
                 "INFERMOD_THREADS must be a whole number of threads >= 1 (or unset), got '" << std::string(text).substr(0, 80) << "'");
  return threads;
}

}  // namespace infermod
