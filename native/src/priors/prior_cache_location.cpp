#include "infermod/priors/prior_cache_location.h"

#include <cstdlib>
#include <filesystem>

namespace infermod {

std::string default_prior_cache() {
  namespace fs = std::filesystem;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  // The XDG convention ignores a relative XDG_CACHE_HOME: it would put the cache wherever the
  // process happens to start.
  if (xdg && *xdg && fs::path(xdg).is_absolute()) return (fs::path(xdg) / "infermod" / "template_priors.bin").string();
  const char* home = std::getenv("HOME");
  if (home && *home) return (fs::path(home) / ".cache" / "infermod" / "template_priors.bin").string();
  return "";
}

std::string resolve_prior_cache(const std::string& setting) {
  if (setting == "default") return default_prior_cache();
  if (setting.empty() || setting == "none") return "";
  return setting;
}

}  // namespace infermod
