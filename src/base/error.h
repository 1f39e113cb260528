// The two kinds of failure the CLI contract distinguishes: bad input data or a
// runtime failure (exit 1), and a wrong command line (exit 2). Messages start
// with "file:line: " where there is a line to name.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace pmlab {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A bad value of one named parameter, thrown by library code, which knows
// parameters by name ("max_dist") and not the flags or keys that set them.
// `detail` reads on from the name: " must be at least 1", ": unknown method
// 'x'". Front ends say the name their way: the CLI as a flag ("--max-dist
// must be ..."), the sweep as its TOML key with the config file and line.
struct ParamError : UsageError {
  ParamError(std::string param, std::string detail)
      : UsageError(param + detail), param_(std::move(param)), detail_(std::move(detail)) {}
  const std::string& param() const { return param_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string param_, detail_;
};

// "file:line: what" (line omitted when 0).
std::string located(const std::string& file, long line, const std::string& what);

}  // namespace pmlab
