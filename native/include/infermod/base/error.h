#pragma once
// The one exception type of the core. Every failure a user can cause (a bad file, a bad
// parameter, a degenerate input) is reported by throwing infermod::Error with a message that
// names the problem; the core never prints, aborts or exits.
#include <sstream>
#include <stdexcept>
#include <string>

namespace infermod {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Thrown when a Progress reports cancellation; the operation leaves its inputs untouched.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled by the user") {}
};

namespace detail {
[[noreturn]] inline void throw_error(const std::string& message) { throw Error(message); }
}  // namespace detail

}  // namespace infermod

/// INFERMOD_CHECK(cond, a << b << c): throw infermod::Error with the streamed message when cond
/// is false. The message is only built on failure.
#define INFERMOD_CHECK(cond, msg)                        \
  do {                                                   \
    if (!(cond)) {                                       \
      std::ostringstream infermod_check_stream_;         \
      infermod_check_stream_ << msg;                     \
      ::infermod::detail::throw_error(infermod_check_stream_.str()); \
    }                                                    \
  } while (0)
