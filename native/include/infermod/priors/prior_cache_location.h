#pragma once
// Where the prior library lives when the user names no file: one per-user cache, shared by the
// CLI and Python, so a template is analyzed once per machine rather than once per run. Blender
// keeps its own file (addon/blender/prior_cache.py) and passes it explicitly.
#include <string>

namespace infermod {

/// The per-user prior library file, following the XDG Base Directory convention:
/// $XDG_CACHE_HOME/infermod/template_priors.bin, or $HOME/.cache/infermod/template_priors.bin
/// when XDG_CACHE_HOME is unset, empty or relative. "" when neither variable gives a folder
/// (then runs go without a cache). The folder is made when the library is first saved.
std::string default_prior_cache();

/// The prior library file a front-end's setting names: "default" = default_prior_cache(),
/// "" or "none" = no cache (""), anything else is the file's path as given.
std::string resolve_prior_cache(const std::string& setting);

}  // namespace infermod
