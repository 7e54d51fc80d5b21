#include "thread_option.h"

#include "infermod/base/thread_limit.h"

namespace infermod::cli {
namespace {
int given_threads = 0;
}  // namespace

void add_threads_option(CLI::App* verb) {
  verb->add_option("--threads", given_threads,
                   "Worker threads (default: every core, or INFERMOD_THREADS); results do not depend on it")
      ->type_name("N")
      ->check(CLI::PositiveNumber);
}

int requested_threads() { return given_threads > 0 ? given_threads : threads_from_environment(); }

}  // namespace infermod::cli
