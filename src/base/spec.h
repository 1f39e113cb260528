// Spec strings name a thing and its parameters: "furnace:le=1,rho=0.5",
// "nanoflann:leaf=20". Built-in scenes and index back ends use the same form.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pmlab {

struct Spec {
  std::string text;  // as given, for messages
  std::string name;
  std::vector<std::pair<std::string, std::string>> params;  // in the order given
};

// Throws UsageError on an empty name, a parameter without '=', or a repeated key.
Spec parse_spec(const std::string& text);

// Reads typed parameters with defaults and, in finish(), rejects every key it
// was not asked for, listing the ones it knows.
class SpecReader {
 public:
  explicit SpecReader(Spec spec) : spec_(std::move(spec)) {}

  const std::string& name() const { return spec_.name; }
  double number(const std::string& key, double fallback);
  // Integers as base/parse_integer.h reads them ("20", "2e5"); UsageError
  // naming the spec, the key and why for anything else.
  long integer(const std::string& key, long fallback);
  uint64_t unsigned_integer(const std::string& key, uint64_t fallback);  // 0..2^64-1
  std::string string(const std::string& key, const std::string& fallback);
  void finish() const;

 private:
  const std::string* find(const std::string& key);
  Spec spec_;
  std::vector<std::string> known_;
};

}  // namespace pmlab
