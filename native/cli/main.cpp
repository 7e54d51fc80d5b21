// infermod command-line tool: the core's pipelines without Blender.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <vector>

#include "infermod/base/error.h"
#include "verbs.h"

int main(int argc, char** argv) {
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
    for (const auto& verb : verbs)
      if (verb.command->parsed()) return verb.run();
  } catch (const infermod::Error& e) {
    std::fprintf(stderr, "infermod: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "infermod: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
