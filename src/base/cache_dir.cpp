#include "base/cache_dir.h"

#include <cstdlib>
#include <filesystem>

namespace pmlab {

std::string user_cache_dir(const std::string& leaf) {
  namespace fs = std::filesystem;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) return (fs::path(xdg) / "pmlab" / leaf).string();
  const char* home = std::getenv("HOME");
  if (home && *home) return (fs::path(home) / ".cache" / "pmlab" / leaf).string();
  return "";
}

}  // namespace pmlab
