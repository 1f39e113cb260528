#include "study/sweep_config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "base/error.h"
#include "base/points_csv.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

namespace fs = std::filesystem;

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

const char* type_name(ParamType t) {
  switch (t) {
    case ParamType::integer:
      return "an integer";
    case ParamType::number:
      return "a number";
    case ParamType::boolean:
      return "true or false";
    case ParamType::text:
      return "a string";
  }
  return "";
}

// "random:N" for an integer parameter: N, read as --points random:N is
// (parse_random_source); the error text when it is not one, "" when it is.
// A seed is refused: the point's seed parameter is the one the sweep uses.
bool parse_random_count(const std::string& s, long long& n, std::string& error) {
  std::optional<RandomSource> r;
  try {
    r = parse_random_source(s);
  } catch (const UsageError& e) {
    error = e.what();
    return true;
  }
  if (!r) return false;
  if (r->seed)
    error = "'" + s + "': a sweep's \"random:N\" takes no seed (the seed parameter sets it)";
  n = static_cast<long long>(r->n);
  return true;
}

// Converts one TOML value; returns an error text ("" when it fits).
std::string to_value(const ParamDef& def, const toml::node& n, ParamValue& v) {
  v = ParamValue{};
  v.type = def.type;
  const std::string expected = std::string("expected ") + type_name(def.type) +
                               (def.takes_none ? " or \"none\"" : "") +
                               (def.type == ParamType::integer ? " (or \"random:N\")" : "");
  if (auto s = n.as_string();
      s && s->get() == "none" && def.takes_none && def.type != ParamType::text) {
    v.none = true;
    v.text = "none";
    return "";
  }
  switch (def.type) {
    case ParamType::integer: {
      if (auto i = n.as_integer()) {
        v.integer = i->get();
      } else {
        auto s = n.as_string();
        std::string error;
        if (!s || !parse_random_count(s->get(), v.integer, error)) return expected;
        if (!error.empty()) return error;
      }
      v.number = double(v.integer);
      v.text = std::to_string(v.integer);
      return "";
    }
    case ParamType::number: {
      if (auto i = n.as_integer()) {
        v.number = double(i->get());
      } else if (auto f = n.as_floating_point()) {
        v.number = f->get();
      } else {
        return expected;
      }
      if (!std::isfinite(v.number)) return "not a finite number";
      v.text = number_text(v.number);
      return "";
    }
    case ParamType::boolean: {
      auto b = n.as_boolean();
      if (!b) return expected;
      v.boolean = b->get();
      v.text = v.boolean ? "true" : "false";
      return "";
    }
    case ParamType::text: {
      auto s = n.as_string();
      if (!s) return expected;
      if (s->get().empty()) return "empty string";
      v.str = s->get();
      v.text = v.str;
      return "";
    }
  }
  return expected;
}

long line_of(const toml::node& n) {
  return long(n.source().begin.line);
}
long line_of(const toml::key& k) {
  return long(k.source().begin.line);
}

struct Ctx {
  std::string file;
  [[noreturn]] void fail(long line, const std::string& what) const {
    throw UsageError(located(file, line, what));
  }
};

const ParamDef* find_def(const std::vector<ParamDef>& defs, const std::string& name) {
  for (const ParamDef& d : defs)
    if (d.name == name) return &d;
  return nullptr;
}

std::vector<std::string> names_of(const std::vector<ParamDef>& defs, ParamRole role) {
  std::vector<std::string> names;
  for (const ParamDef& d : defs)
    if (d.role == role) names.push_back(d.name);
  return names;
}

ParamValue value_at(const Ctx& c, const ParamDef& def, const toml::node& n,
                    const std::string& key) {
  ParamValue v;
  const std::string error = to_value(def, n, v);
  if (!error.empty()) c.fail(line_of(n), key + ": " + error);
  v.line = line_of(n);  // for the kind's messages about this value
  return v;
}

void read_table(const Ctx& c, const toml::table& t, const std::string& table,
                const std::vector<ParamDef>& defs, const std::string& kind, bool arrays,
                std::vector<Axis>& axes, std::vector<std::pair<std::string, std::string>>& seen) {
  for (auto&& [key, node] : t) {
    const std::string name(key.str());
    const std::string where = "[" + table + "] " + name;
    const ParamDef* def = find_def(defs, name);
    if (!def)
      c.fail(line_of(key), where + ": unknown parameter of kind '" + kind +
                               "' (build: " + join(names_of(defs, ParamRole::build)) +
                               "; query: " + join(names_of(defs, ParamRole::query)) + ")");
    for (const auto& [other, other_table] : seen)
      if (other == name)
        c.fail(line_of(key), where + ": already given in [" + other_table +
                                 "] (a parameter belongs to one table)");
    seen.emplace_back(name, table);
    if (table == "build" && def->role == ParamRole::query)
      c.fail(line_of(key), where + ": a query parameter: put it in [query] or [fixed]");
    if (table == "query" && def->role == ParamRole::build)
      c.fail(line_of(key), where + ": a build parameter: put it in [build] or [fixed]");
    Axis axis{name, {}, line_of(key)};
    if (const toml::array* a = node.as_array()) {
      if (!arrays) c.fail(line_of(node), where + ": [fixed] takes one value, not an array");
      if (a->empty()) c.fail(line_of(node), where + ": empty array (an axis needs a value)");
      std::map<std::string, long> lines;  // of each value's text
      for (const toml::node& e : *a) {
        axis.values.push_back(value_at(c, *def, e, where));
        const ParamValue& v = axis.values.back();
        // Two equal points would be two rows of one point, which --resume refuses.
        const auto [it, fresh] = lines.emplace(v.text, v.line);
        if (!fresh)
          c.fail(v.line, where + ": " + v.text + " is given twice (also on line " +
                             std::to_string(it->second) + "): each point would be run twice");
      }
    } else if (node.is_table()) {
      c.fail(line_of(node), where + ": expected a value or an array of values, not a table");
    } else {
      axis.values.push_back(value_at(c, *def, node, where));
    }
    axes.push_back(std::move(axis));
  }
  // toml++ iterates a table in key order; the grid's order is the file's.
  std::stable_sort(axes.begin(), axes.end(),
                   [](const Axis& a, const Axis& b) { return a.line < b.line; });
}

// [quick]: the overrides `pmlab sweep --quick` applies (smaller sizes, for
// experiments/run --quick). A key of [quick.fixed], [quick.build] or
// [quick.query] leaves the other two of those tables and is set in its own
// (in place when the table has it, else after the table's keys: [quick]
// comes after [fixed], [build] and [query] in the file); a top-level key of
// [quick] (repetitions) replaces the top-level one and leaves all three.
// Checked whether or not it is applied; the config has no [quick] after it.
void apply_quick(const Ctx& c, toml::table& root, bool apply) {
  toml::node* q = root.get("quick");
  if (!q) return;
  toml::table* quick = q->as_table();
  if (!quick) c.fail(line_of(*q), "quick: expected a table [quick]");
  const std::vector<std::string> tables = {"fixed", "build", "query"};
  struct Override {
    std::string table;  // "" for the top level
    const toml::key* key;
    toml::node* node;
  };
  std::vector<Override> overrides;
  for (auto&& [key, node] : *quick) {
    const std::string name(key.str());
    if (name == "repetitions") {
      overrides.push_back({"", &key, &node});
      continue;
    }
    if (std::find(tables.begin(), tables.end(), name) == tables.end())
      c.fail(line_of(key),
             "[quick] " + name + ": unknown key (known: repetitions, " + join(tables) + ")");
    toml::table* t = node.as_table();
    if (!t) c.fail(line_of(node), "[quick] " + name + ": expected a table [quick." + name + "]");
    for (auto&& [k, v] : *t) overrides.push_back({name, &k, &v});
  }
  std::stable_sort(overrides.begin(), overrides.end(), [](const Override& a, const Override& b) {
    return line_of(*a.key) < line_of(*b.key);
  });
  long last = 0;
  for (const std::string& table : tables)
    if (const toml::table* t = root.get_as<toml::table>(table))
      for (auto&& [key, node] : *t) last = std::max({last, line_of(key), line_of(node)});
  for (size_t i = 0; i < overrides.size(); ++i) {
    const Override& o = overrides[i];
    const std::string where =
        "[quick" + (o.table.empty() ? "" : "." + o.table) + "] " + std::string(o.key->str());
    if (line_of(*o.key) <= last)
      c.fail(line_of(*o.key), where + ": [quick] must come after [fixed], [build] and [query]");
    for (size_t j = 0; j < i; ++j)
      if (overrides[j].key->str() == o.key->str())
        c.fail(line_of(*o.key), where + ": already given in [quick" +
                                    (overrides[j].table.empty() ? "" : "." + overrides[j].table) +
                                    "] (a parameter belongs to one table)");
  }
  if (apply) {
    for (Override& o : overrides) {
      const std::string name(o.key->str());
      for (const std::string& table : tables)
        if (table != o.table)
          if (toml::table* other = root.get_as<toml::table>(table)) other->erase(name);
      toml::table* target = &root;
      if (!o.table.empty()) {
        if (!root.get(o.table)) root.insert(o.table, toml::table{});
        target = root.get_as<toml::table>(o.table);
        if (!target)
          c.fail(line_of(*root.get(o.table)), o.table + ": expected a table [" + o.table + "]");
      }
      target->insert_or_assign(*o.key, std::move(*o.node));  // an existing key keeps its place
    }
  }
  root.erase("quick");
}

std::string required_string(const Ctx& c, const toml::table& root, const std::string& key) {
  const toml::node* n = root.get(key);
  if (!n) c.fail(0, "missing top-level key '" + key + "'");
  auto s = n->as_string();
  if (!s) c.fail(line_of(*n), key + ": expected a string");
  if (s->get().empty()) c.fail(line_of(*n), key + ": empty string");
  return s->get();
}

}  // namespace

ParamValue parse_param_value(const ParamDef& def, const std::string& text) {
  toml::table t;
  try {
    t = toml::parse("v = " +
                    (def.type == ParamType::text || text.rfind("random:", 0) == 0 || text == "none"
                         ? "'" + text + "'"
                         : text));
  } catch (const toml::parse_error&) {
    throw UsageError(def.name + ": cannot read '" + text + "'");
  }
  ParamValue v;
  const std::string error = to_value(def, *t.get("v"), v);
  if (!error.empty()) throw UsageError(def.name + ": " + error + ", got '" + text + "'");
  return v;
}

namespace {

SweepConfig parse_config(const std::string& text, const std::string& path, bool quick) {
  const Ctx c{path};
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    c.fail(long(e.source().begin.line), std::string(e.description()));
  }
  apply_quick(c, root, quick);
  const std::vector<std::string> top = {"name",  "kind",  "repetitions", "description", "group",
                                        "fixed", "build", "query",       "quick"};
  for (auto&& [key, node] : root) {
    (void)node;
    if (std::find(top.begin(), top.end(), key.str()) == top.end())
      c.fail(line_of(key),
             "unknown top-level key '" + std::string(key.str()) + "' (known: " + join(top) + ")");
  }
  SweepConfig cfg;
  cfg.path = path;
  cfg.name = required_string(c, root, "name");
  if (cfg.name.find_first_not_of(
          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.") !=
          std::string::npos ||
      cfg.name[0] == '.')
    c.fail(line_of(*root.get("name")),
           "name: letters, digits, '-', '_' and '.' only (it names files), got '" + cfg.name + "'");
  cfg.kind = required_string(c, root, "kind");
  const std::vector<std::string>& kinds = sweep_kinds();
  if (std::find(kinds.begin(), kinds.end(), cfg.kind) == kinds.end())
    c.fail(line_of(*root.get("kind")),
           "kind: unknown kind '" + cfg.kind + "' (known: " + join(kinds) + ")");
  if (const toml::node* n = root.get("repetitions")) {
    auto i = n->as_integer();
    if (!i) c.fail(line_of(*n), "repetitions: expected an integer");
    if (i->get() < 1) c.fail(line_of(*n), "repetitions: must be at least 1");
    cfg.repetitions = i->get();
  }
  for (const char* key : {"description", "group"})
    if (const toml::node* n = root.get(key)) {
      auto s = n->as_string();
      if (!s) c.fail(line_of(*n), std::string(key) + ": expected a string");
      if (std::string(key) == "description") cfg.description = s->get();
    }
  const std::vector<ParamDef>& defs = sweep_kind_params(cfg.kind);
  std::vector<std::pair<std::string, std::string>> seen;
  for (const std::string table : {"fixed", "build", "query"}) {
    const toml::node* n = root.get(table);
    if (!n) continue;
    const toml::table* t = n->as_table();
    if (!t) c.fail(line_of(*n), table + ": expected a table [" + table + "]");
    std::vector<Axis>& axes = table == "fixed"   ? cfg.fixed
                              : table == "build" ? cfg.build
                                                 : cfg.query;
    read_table(c, *t, table, defs, cfg.kind, table != "fixed", axes, seen);
  }
  for (const auto& [name, table] : seen)
    if (name == "repetitions" && root.get("repetitions"))
      c.fail(line_of(*root.get("repetitions")),
             "repetitions: given at the top level and in [" + table + "]");
  std::ostringstream json;
  json << toml::json_formatter{root};
  cfg.json = json.str();
  return cfg;
}

}  // namespace

SweepConfig parse_sweep_config(const std::string& text, const std::string& path, bool quick) {
  SweepConfig cfg = parse_config(text, path, quick);
  // A stale [quick] fails every run, not only --quick ones.
  if (!quick) try {
      parse_config(text, path, true);
    } catch (const UsageError& e) {
      throw UsageError(std::string(e.what()) + " (with [quick] applied, as --quick does)");
    }
  return cfg;
}

SweepConfig load_sweep_config(const std::string& path, bool quick) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a sweep config");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open sweep config");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read sweep config");
  return parse_sweep_config(text.str(), path, quick);
}

namespace {

// The product of the axes' lengths; false when it does not fit in 64 bits.
bool axes_product(const std::vector<Axis>& axes, uint64_t& n) {
  n = 1;
  for (const Axis& a : axes)
    if (__builtin_mul_overflow(n, uint64_t(a.values.size()), &n)) return false;
  return true;
}

[[noreturn]] void too_many(const SweepConfig& config) {
  throw UsageError(config.path + ": the grid has more than 2^64 - 1 points (" +
                   "the product of the axes' lengths does not fit in 64 bits)");
}

}  // namespace

std::optional<uint64_t> grid_count(const SweepConfig& config) {
  uint64_t b = 0, q = 0, n = 0;
  if (!axes_product(config.build, b) || !axes_product(config.query, q) ||
      __builtin_mul_overflow(b, q, &n))
    return std::nullopt;
  return n;
}

size_t grid_size(const SweepConfig& config) {
  const std::optional<uint64_t> n = grid_count(config);
  if (!n) too_many(config);
  return size_t(*n);
}

namespace {

// threads = 0 means all cores: the row says how many that was.
void resolve_threads(Params& p) {
  const ParamValue& t = p.get("threads");
  if (t.integer == 0) {
    ParamValue v = t;
    v.integer = std::max(1u, std::thread::hardware_concurrency());
    v.number = double(v.integer);
    v.text = std::to_string(v.integer);
    p.set("threads", v);
  }
}

// Sets combination c of the axes (mixed radix, the last axis fastest).
void set_combination(const std::vector<Axis>& axes, uint64_t c, Params& p) {
  for (size_t i = axes.size(); i-- > 0;) {
    const uint64_t n = axes[i].values.size();
    p.set(axes[i].name, axes[i].values[size_t(c % n)]);
    c /= n;
  }
}

}  // namespace

Grid::Grid(const SweepConfig& config, int threads_default) : config_(&config) {
  if (!grid_count(config)) too_many(config);
  axes_product(config.build, builds_);
  axes_product(config.query, per_build_);
  const std::vector<ParamDef>& defs = sweep_kind_params(config.kind);
  std::vector<ParamValue> base;
  for (const ParamDef& d : defs) {
    if (d.name == "repetitions" && config.repetitions)
      base.push_back(integer_value(*config.repetitions));
    else if (d.name == "threads")
      base.push_back(integer_value(threads_default));
    else
      base.push_back(d.default_value);
  }
  fixed_ = Params(&defs, base);
  for (const Axis& a : config.fixed) fixed_.set(a.name, a.values[0]);
}

GridPoint Grid::point(uint64_t b, uint64_t q) const {
  GridPoint p{size_t(b * per_build_ + q), fixed_};
  set_combination(config_->build, b, p.params);
  set_combination(config_->query, q, p.params);
  resolve_threads(p.params);
  return p;
}

std::vector<BuildGroup> expand_grid(const SweepConfig& config, int threads_default) {
  const Grid grid(config, threads_default);
  std::vector<BuildGroup> groups;
  for (uint64_t b = 0; b < grid.builds(); ++b) {
    BuildGroup g;
    grid.for_each_in_build(b, [&](GridPoint p) { g.points.push_back(std::move(p)); });
    g.build = g.points.front().params;
    groups.push_back(std::move(g));
  }
  return groups;
}

}  // namespace pmlab
