#include "cli/sweep_describe.h"

#include <algorithm>
#include <vector>

#include "cli/cli_common.h"
#include "study/sweep.h"

namespace pmlab::cli {

namespace {

Json json_value(const ParamDef& d, const ParamValue& v) {
  if (is_none(d, v)) return nullptr;
  switch (v.type) {
    case ParamType::integer:
      return v.integer;
    case ParamType::number:
      return v.number;
    case ParamType::boolean:
      return v.boolean;
    case ParamType::text:
      return v.str;
  }
  return nullptr;
}

Json json_params(const std::vector<ParamDef>& defs, bool common) {
  Json a = Json::array();
  for (const ParamDef& d : defs) {
    if (d.common != common) continue;
    Json p;
    p["name"] = d.name;
    p["type"] = param_type_name(d.type);
    p["default"] = json_value(d, d.default_value);
    if (d.cli_default) p["cli_default"] = json_value(d, *d.cli_default);
    p["role"] = param_role_name(d.role);
    p["doc"] = d.doc;
    a.push_back(p);
  }
  return a;
}

// The names (the text form gives their docs too).
Json json_columns(const std::vector<ColumnDef>& columns) {
  Json a = Json::array();
  for (const ColumnDef& c : columns) a.push_back(c.name);
  return a;
}

constexpr size_t kLineWidth = 100;

// `text` from column `start` on, wrapped at kLineWidth (at least 40
// characters a line), continued lines indented to `start`.
std::string wrapped(const std::string& text, size_t start) {
  const size_t width = std::max<size_t>(40, kLineWidth > start ? kLineWidth - start : 0);
  std::string out, line;
  size_t from = 0;
  while (from < text.size()) {
    size_t to = text.find(' ', from);
    if (to == std::string::npos) to = text.size();
    const std::string word = text.substr(from, to - from);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n" + std::string(start, ' ');
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    from = to + 1;
  }
  return out + line;
}

std::string default_text(const ParamDef& d) {
  std::string s = is_none(d, d.default_value) ? "none" : d.default_value.text;
  if (d.cli_default)
    s += " (CLI default " + (is_none(d, *d.cli_default) ? "none" : d.cli_default->text) + ")";
  return s;
}

void param_table(const std::vector<ParamDef>& defs, bool common, std::ostream& out) {
  std::vector<std::vector<std::string>> rows = {{"name", "type", "role", "default", "doc"}};
  for (const ParamDef& d : defs)
    if (d.common == common)
      rows.push_back(
          {d.name, param_type_name(d.type), param_role_name(d.role), default_text(d), d.doc});
  std::vector<size_t> width(4, 0);
  for (const auto& r : rows)
    for (size_t c = 0; c < width.size(); ++c) width[c] = std::max(width[c], r[c].size());
  size_t start = 2;
  for (size_t w : width) start += w + 2;
  for (const auto& r : rows) {
    out << "  ";
    for (size_t c = 0; c < width.size(); ++c)
      out << r[c] << std::string(width[c] - r[c].size() + 2, ' ');
    out << wrapped(r[4], start) << "\n";
  }
}

void column_list(const char* title, const std::vector<ColumnDef>& columns, std::ostream& out) {
  out << "  " << title << "\n";
  size_t width = 0;
  for (const ColumnDef& c : columns) width = std::max(width, c.name.size());
  for (const ColumnDef& c : columns)
    out << "    " << c.name << std::string(width - c.name.size() + 2, ' ')
        << wrapped(c.doc, 4 + width + 2) << "\n";
}

void describe_text(const std::vector<const SweepKindInfo*>& kinds, std::ostream& out) {
  out << "Every kind takes:\n";
  param_table(sweep_common_params(), true, out);
  for (const SweepKindInfo* k : kinds) {
    const std::unique_ptr<SweepKind> kind = k->make();
    out << "\n" << wrapped("kind = \"" + k->name + "\": " + k->summary, 0) << "\n";
    param_table(kind->params(), false, out);
    column_list(
        "timings (<name>_median_s, _min_s, _max_s over the repetitions; _reps_s each one, "
        "';'-joined):",
        kind->timings(), out);
    column_list("figures (empty: does not apply):", kind->figures(), out);
    std::string columns;
    for (const std::string& c : sweep_columns(*kind)) columns += (columns.empty() ? "" : ", ") + c;
    out << "  CSV columns: " << wrapped(columns, 15) << "\n";
  }
}

}  // namespace

void describe_sweep_kinds(const std::string& kind, bool json, std::ostream& out) {
  std::vector<const SweepKindInfo*> kinds;
  if (kind.empty()) {
    for (const SweepKindInfo& k : sweep_kind_registry()) kinds.push_back(&k);
  } else {
    kinds.push_back(&sweep_kind_info(kind));  // UsageError listing the kinds
  }
  if (!json) return describe_text(kinds, out);
  Json j;
  j["kinds"] = Json::array();
  for (const SweepKindInfo* k : kinds) {
    const std::unique_ptr<SweepKind> made = k->make();
    Json o;
    o["name"] = k->name;
    o["description"] = k->summary;
    o["params"] = json_params(made->params(), false);
    o["timings"] = json_columns(made->timings());
    o["figures"] = json_columns(made->figures());
    j["kinds"].push_back(o);
  }
  j["common"] = json_params(sweep_common_params(), true);
  out << j.dump(2) << std::endl;
}

}  // namespace pmlab::cli
