#pragma once
// --threads N for the verbs that do heavy work; main() applies it (or INFERMOD_THREADS) for the
// whole run (base/thread_limit.h).
#include <CLI/CLI.hpp>

namespace infermod::cli {

/// Adds --threads N to a verb.
void add_threads_option(CLI::App* verb);
/// The --threads given, else INFERMOD_THREADS, else 0 (every core).
int requested_threads();

}  // namespace infermod::cli
