// The two kinds of failure the CLI contract distinguishes: bad input data or a
// runtime failure (exit 1), and a wrong command line (exit 2). Messages start
// with "file:line: " where there is a line to name.
#pragma once

#include <stdexcept>
#include <string>

namespace pmlab {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "file:line: what" (line omitted when 0).
std::string located(const std::string& file, long line, const std::string& what);

}  // namespace pmlab
