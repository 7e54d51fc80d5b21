// infermod command-line tool: the core's pipelines without Blender.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <vector>

#include "infermod/base/error.h"
#include "infermod/base/printable_text.h"
#include "infermod/base/thread_limit.h"
#include "thread_option.h"
#include "verbs.h"

int main(int argc, char** argv) {
  // Result lines reach a pipe or a log as they are printed, not when a buffer fills.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  CLI::App app{"infermod: recognize template meshes in point clouds and rebuild them as solids"};
  app.set_version_flag("--version", std::string("infermod ") + INFERMOD_VERSION);
  app.require_subcommand(1);

  const std::vector<infermod::cli::Verb> verbs = {
      infermod::cli::add_info_verb(app),
      infermod::cli::add_convert_verb(app),
      infermod::cli::add_mesh_verb(app),
      infermod::cli::add_analyze_verb(app),
      infermod::cli::add_generate_verb(app),
      infermod::cli::add_pile_verb(app),
      infermod::cli::add_scan_verb(app),
      infermod::cli::add_eval_verb(app),
      infermod::cli::add_reconstruct_verb(app),
      infermod::cli::add_tile_verb(app),
      infermod::cli::add_merge_verb(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    const infermod::ThreadLimit threads(infermod::cli::requested_threads());
    for (const auto& verb : verbs)
      if (verb.command->parsed()) return verb.run();
  } catch (const infermod::Error& e) {
    // The readers cut what they quote; this bounds any other message (a JSON parser's excerpt).
    const std::string text(e.what());
    std::fprintf(stderr, "infermod: error: %s%s\n", infermod::utf8_safe(text.substr(0, 2000)).c_str(), text.size() > 2000 ? "..." : "");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "infermod: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
