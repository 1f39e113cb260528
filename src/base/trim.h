// Whitespace trimming for text read from files, sysfs and the environment.
#pragma once

#include <string>

namespace pmlab {

// s without leading and trailing spaces, tabs, CRs and newlines.
inline std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

}  // namespace pmlab
