#include "base/spec.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>

#include "base/error.h"
#include "base/parse_integer.h"

namespace pmlab {

Spec parse_spec(const std::string& text) {
  Spec spec;
  spec.text = text;
  size_t colon = text.find(':');
  spec.name = text.substr(0, colon);
  if (spec.name.empty()) throw UsageError("'" + text + "': empty name");
  if (colon == std::string::npos) return spec;
  std::string rest = text.substr(colon + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    size_t comma = rest.find(',', start);
    std::string item =
        rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("'" + text + "': expected key=value, got '" + item + "'");
    std::string key = item.substr(0, eq);
    for (auto& [k, v] : spec.params)
      if (k == key) throw UsageError("'" + text + "': parameter '" + key + "' given twice");
    spec.params.emplace_back(key, item.substr(eq + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return spec;
}

const std::string* SpecReader::find(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  for (auto& [k, v] : spec_.params)
    if (k == key) return &v;
  return nullptr;
}

double SpecReader::number(const std::string& key, double fallback) {
  const std::string* v = find(key);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || errno == ERANGE || !std::isfinite(d))
    throw UsageError("'" + spec_.text + "': " + key + " = '" + *v + "' is not a finite number");
  return d;
}

long SpecReader::integer(const std::string& key, long fallback) {
  const std::string* v = find(key);
  if (!v) return fallback;
  long i = 0;
  const std::string why = parse_integer<long>(*v, LONG_MIN, LONG_MAX, &i);
  if (!why.empty()) throw UsageError("'" + spec_.text + "': " + key + " = '" + *v + "': " + why);
  return i;
}

uint64_t SpecReader::unsigned_integer(const std::string& key, uint64_t fallback) {
  const std::string* v = find(key);
  if (!v) return fallback;
  uint64_t i = 0;
  const std::string why = parse_unsigned(*v, 0, UINT64_MAX, &i);
  if (!why.empty()) throw UsageError("'" + spec_.text + "': " + key + " = '" + *v + "': " + why);
  return i;
}

std::string SpecReader::string(const std::string& key, const std::string& fallback) {
  const std::string* v = find(key);
  return v ? *v : fallback;
}

void SpecReader::finish() const {
  for (auto& [k, v] : spec_.params) {
    if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
    std::string list;
    for (auto& n : known_) list += (list.empty() ? "" : ", ") + n;
    throw UsageError("'" + spec_.text + "': unknown parameter '" + k + "' for " + spec_.name +
                     (known_.empty() ? " (it takes none)" : " (known: " + list + ")"));
  }
}

}  // namespace pmlab
