#include "base/spec.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>

#include "base/error.h"
#include "base/parse_integer.h"
#include "base/shortest_text.h"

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

const std::string* SpecReader::find(const std::string& key, const char* type,
                                    const std::string& fallback, const std::string& doc) {
  auto same = [&](const SpecParam& p) { return p.key == key; };
  if (std::none_of(asked_.begin(), asked_.end(), same))
    asked_.push_back({key, type, fallback, doc});
  for (auto& [k, v] : spec_.params)
    if (k == key) return &v;
  return nullptr;
}

double SpecReader::number(const std::string& key, double fallback, const std::string& doc) {
  const std::string* v = find(key, "number", shortest_text(fallback), doc);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || errno == ERANGE || !std::isfinite(d))
    throw UsageError("'" + spec_.text + "': " + key + " = '" + *v + "' is not a finite number");
  return d;
}

long SpecReader::integer(const std::string& key, long fallback, const std::string& doc) {
  const std::string* v = find(key, "integer", std::to_string(fallback), doc);
  if (!v) return fallback;
  long i = 0;
  const std::string why = parse_integer<long>(*v, LONG_MIN, LONG_MAX, &i);
  if (!why.empty()) throw UsageError("'" + spec_.text + "': " + key + " = '" + *v + "': " + why);
  return i;
}

uint64_t SpecReader::unsigned_integer(const std::string& key, uint64_t fallback,
                                      const std::string& doc) {
  const std::string* v = find(key, "unsigned", std::to_string(fallback), doc);
  if (!v) return fallback;
  uint64_t i = 0;
  const std::string why = parse_unsigned(*v, 0, UINT64_MAX, &i);
  if (!why.empty()) throw UsageError("'" + spec_.text + "': " + key + " = '" + *v + "': " + why);
  return i;
}

std::string SpecReader::string(const std::string& key, const std::string& fallback,
                               const std::string& doc) {
  const std::string* v = find(key, "string", fallback, doc);
  return v ? *v : fallback;
}

std::vector<std::pair<std::string, std::string>> SpecReader::unasked() const {
  std::vector<std::pair<std::string, std::string>> rest;
  for (const auto& kv : spec_.params)  // not a structured binding: clang 14 cannot capture one
    if (std::none_of(asked_.begin(), asked_.end(),
                     [&](const SpecParam& p) { return p.key == kv.first; }))
      rest.push_back(kv);
  return rest;
}

void SpecReader::finish() const {
  const auto rest = unasked();
  if (rest.empty()) return;
  std::string list;
  for (auto& p : asked_) list += (list.empty() ? "" : ", ") + p.key;
  throw UsageError("'" + spec_.text + "': unknown parameter '" + rest.front().first + "' for " +
                   spec_.name + (asked_.empty() ? " (it takes none)" : " (known: " + list + ")"));
}

}  // namespace pmlab
