#include "cli/integer_option.h"

#include "base/error.h"

namespace pmlab::cli {

void throw_integer_error(const std::string& flag, const std::string& text, const std::string& why,
                         const std::string& range) {
  if (why == "not an integer" || why == "not a whole number")
    throw UsageError(flag + " '" + text + "': " + why + " (an integer in " + range +
                     ", as 200000 or 2e5)");
  throw UsageError(flag + " " + text + ": " + why);
}

}  // namespace pmlab::cli
