#include "base/error.h"

namespace pmlab {

std::string located(const std::string& file, long line, const std::string& what) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + what;
}

}  // namespace pmlab
