// pmlab sweep --describe [KIND] [--json]: every registered sweep kind (or
// one), its parameters (type, role, default, the CLI's default where it
// differs, one line of doc), timings and figures, from the kinds' own
// tables (src/study/kinds/).
#pragma once

#include <ostream>
#include <string>

namespace pmlab::cli {

// UsageError listing the kinds for an unknown kind ("" is every kind).
void describe_sweep_kinds(const std::string& kind, bool json, std::ostream& out);

}  // namespace pmlab::cli
