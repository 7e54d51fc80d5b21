#pragma once
// Each CLI verb registers its subcommand and the function that runs it. A verb file holds
// only argument handling and printing; the work is one call into the core.
#include <CLI/CLI.hpp>
#include <functional>

namespace infermod::cli {

/// A registered subcommand and the function that runs it after parsing (returns the exit code).
struct Verb {
  CLI::App* command = nullptr;
  std::function<int()> run;
};

Verb add_info_verb(CLI::App& app);
Verb add_convert_verb(CLI::App& app);
Verb add_mesh_verb(CLI::App& app);
Verb add_analyze_verb(CLI::App& app);
Verb add_generate_verb(CLI::App& app);
Verb add_pile_verb(CLI::App& app);
Verb add_scan_verb(CLI::App& app);
Verb add_eval_verb(CLI::App& app);
Verb add_reconstruct_verb(CLI::App& app);
Verb add_tile_verb(CLI::App& app);
Verb add_merge_verb(CLI::App& app);

}  // namespace infermod::cli
