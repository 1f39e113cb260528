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

// A parameter as a reader was asked for it: the declaration that listings
// (`pmlab knn --list`) and messages are made from.
struct SpecParam {
  std::string key;
  std::string type;      // "number", "integer", "unsigned", "string"
  std::string fallback;  // the default, as text
  std::string doc;       // may be empty
};

// Reads typed parameters with defaults and, in finish(), rejects every key it
// was not asked for, listing the ones it knows. Each read declares its key
// (with type, default and doc), so a reader over an empty spec lists what a
// thing takes.
class SpecReader {
 public:
  explicit SpecReader(Spec spec) : spec_(std::move(spec)) {}

  const std::string& name() const { return spec_.name; }
  double number(const std::string& key, double fallback, const std::string& doc = "");
  // Integers as base/parse_integer.h reads them ("20", "2e5"); UsageError
  // naming the spec, the key and why for anything else.
  long integer(const std::string& key, long fallback, const std::string& doc = "");
  uint64_t unsigned_integer(const std::string& key, uint64_t fallback,  // 0..2^64-1
                            const std::string& doc = "");
  std::string string(const std::string& key, const std::string& fallback,
                     const std::string& doc = "");
  void finish() const;

  // Every parameter asked for so far, in the order first asked.
  const std::vector<SpecParam>& asked() const { return asked_; }
  // The parameters given that were not asked for (finish() refuses them).
  std::vector<std::pair<std::string, std::string>> unasked() const;

 private:
  const std::string* find(const std::string& key, const char* type, const std::string& fallback,
                          const std::string& doc);
  Spec spec_;
  std::vector<SpecParam> asked_;
};

}  // namespace pmlab
