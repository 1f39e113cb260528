// A number as the shortest text that reads back as the same value of its
// type ("0", "0.5", "1e-09"), locale-independent: what spec strings,
// listings and the CSVs print, so that a printed value round-trips.
#pragma once

#include <charconv>
#include <string>

namespace pmlab {

template <typename T>
std::string shortest_text(T v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

}  // namespace pmlab
