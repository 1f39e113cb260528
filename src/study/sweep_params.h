// Sweep parameters, declared once per kind: a ParamTable lists each
// parameter's name (the TOML key and CSV column), role (build or query), one
// line of doc and the struct field it sets; its type and default come from
// that field (its initializer), or from a sweep_default() stated beside it
// where the sweep's default differs from the library's (then --describe shows
// both). The kind then reads each grid point as its own typed struct.
//
//   const ParamTable<ScenePoint>& scene_params() {
//     using P = ParamTable<ScenePoint>;
//     static const P t = {
//         P::repetitions(),
//         P::param("photons", at(&ScenePoint::trace, &TraceParams::photons), ParamRole::build,
//                  "stored photons to trace", sweep_default(20000)),
//         P::param("maps", named(at(&ScenePoint::maps, &MapSetParams::mode), parse_map_mode,
//                                map_mode_name), ParamRole::build, "single, topology or auto"),
//         ...};
//     return t;
//   }
//
// Field types: integers (TOML integers or "random:N"; a negative value for an
// unsigned field, or one out of the field's range, is a ParamError), float
// and double (numbers), bool, std::string; std::optional<T> takes "none" (no
// value, its default); named(binding, parse, name) a string read by a library
// parser (an enum); none_is(binding, value, detail) a field whose `value`
// means "none". The kind's timings and figures are named struct fields too
// (TimingTable, FigureTable), listed in CSV order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "base/error.h"

namespace pmlab {

enum class ParamType { integer, number, boolean, text };
enum class ParamRole { build, query };

// "int", "float", "bool", "string" (--describe).
const char* param_type_name(ParamType type);
const char* param_role_name(ParamRole role);

struct ParamValue {
  ParamType type = ParamType::text;
  bool none = false;  // "none": no value (max_dist without a limit)
  long long integer = 0;
  double number = 0;  // also set for integers
  bool boolean = false;
  std::string str;   // text parameters
  std::string text;  // the CSV form: decimal integer, shortest round-trip number, true/false, text
  long line = 0;     // the config's line that sets it; 0: not set there (a default)
};

// The shortest decimal form that reads back to the same double.
std::string number_text(double v);

ParamValue integer_value(long long v);
ParamValue number_value(double v);
ParamValue boolean_value(bool v);
ParamValue text_value(const std::string& v);
ParamValue none_value(ParamType type);  // for text: the string "none"

struct ParamDef {
  std::string name;  // the TOML key and the CSV column
  ParamType type = ParamType::text;
  ParamRole role = ParamRole::build;
  std::string doc;          // one line (--describe)
  bool takes_none = false;  // "none" is a value: no limit, no file
  ParamValue default_value;
  // The library's default (its field's initializer, the CLI's default) where
  // the sweep states another.
  std::optional<ParamValue> cli_default;
  // The name library code gives it in a ParamError, where that is not `name`.
  std::string library;
  bool common = false;  // every kind takes it (sweep_common_params)
};

// Whether `v` is "none" for `def` (for a text parameter: the string "none").
bool is_none(const ParamDef& def, const ParamValue& v);

// A full parameter set: one value per definition, in the definitions' order.
class Params {
 public:
  Params() = default;
  Params(const std::vector<ParamDef>* defs, std::vector<ParamValue> values)
      : defs_(defs), values_(std::move(values)) {}
  const std::vector<ParamDef>& defs() const { return *defs_; }
  const std::vector<ParamValue>& values() const { return values_; }
  const ParamValue& get(const std::string& name) const;  // std::logic_error when unknown
  void set(const std::string& name, ParamValue value);
  long long integer(const std::string& name) const { return get(name).integer; }
  double number(const std::string& name) const { return get(name).number; }
  bool boolean(const std::string& name) const { return get(name).boolean; }
  const std::string& str(const std::string& name) const { return get(name).str; }
  bool none(const std::string& name) const { return get(name).none; }
  // "name=text name=text ..." for --dry-run and messages.
  std::string describe() const;

 private:
  const std::vector<ParamDef>* defs_ = nullptr;
  std::vector<ParamValue> values_;
};

// The fields every kind's point has (the common parameters).
struct SweepCommon {
  long long repetitions = 3;  // also the top-level key
  int threads = 0;            // 0: pmlab sweep's --threads (all cores when that is 0)
};

// ---- Bindings: how a parameter reaches its field.

namespace param_detail {

template <class T, class = void>
struct Conv;

template <class T>
struct Conv<T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>> {
  static constexpr ParamType type = ParamType::integer;
  static constexpr bool takes_none = false;
  static T from(const ParamValue& v, const std::string& name) {
    if constexpr (std::is_unsigned_v<T>) {
      if (v.integer < 0) throw ParamError(name, " must be >= 0");
      if ((unsigned long long)v.integer > (unsigned long long)std::numeric_limits<T>::max())
        throw ParamError(name, " is out of range (at most " +
                                   std::to_string(std::numeric_limits<T>::max()) + ")");
    } else {
      if (v.integer < (long long)std::numeric_limits<T>::min() ||
          v.integer > (long long)std::numeric_limits<T>::max())
        throw ParamError(name, " is out of range");
    }
    return T(v.integer);
  }
  static ParamValue to(T t) { return integer_value((long long)t); }
};

// A float's default reads as its shortest decimal (0.1f is 0.1, as written).
double float_as_written(float f);

template <class T>
struct Conv<T, std::enable_if_t<std::is_floating_point_v<T>>> {
  static constexpr ParamType type = ParamType::number;
  static constexpr bool takes_none = false;
  static T from(const ParamValue& v, const std::string&) { return T(v.number); }
  static ParamValue to(T t) {
    if constexpr (std::is_same_v<T, float>)
      return number_value(float_as_written(t));
    else
      return number_value(double(t));
  }
};

template <>
struct Conv<bool> {
  static constexpr ParamType type = ParamType::boolean;
  static constexpr bool takes_none = false;
  static bool from(const ParamValue& v, const std::string&) { return v.boolean; }
  static ParamValue to(bool b) { return boolean_value(b); }
};

template <>
struct Conv<std::string> {
  static constexpr ParamType type = ParamType::text;
  static constexpr bool takes_none = false;
  static std::string from(const ParamValue& v, const std::string&) { return v.str; }
  static ParamValue to(const std::string& s) { return text_value(s); }
};

template <class T>
struct Conv<std::optional<T>> {
  static constexpr ParamType type = Conv<T>::type;
  static constexpr bool takes_none = true;
  static std::optional<T> from(const ParamValue& v, const std::string& name) {
    if (v.none || (type == ParamType::text && v.str == "none")) return std::nullopt;
    return Conv<T>::from(v, name);
  }
  static ParamValue to(const std::optional<T>& t) { return t ? Conv<T>::to(*t) : none_value(type); }
};

template <class Obj, class M>
decltype(auto) follow(Obj& o, M m) {
  return (o.*m);
}
template <class Obj, class M, class... Ms>
decltype(auto) follow(Obj& o, M m, Ms... ms) {
  return follow(o.*m, ms...);
}

// The field a binding (a member pointer, or one of the below) reaches in p.
template <class Point, class B>
decltype(auto) field_of(const B& binding, Point& p) {
  if constexpr (std::is_member_object_pointer_v<B>)
    return (p.*binding);
  else
    return binding.field(p);
}

}  // namespace param_detail

// A field reached through members: at(&ScenePoint::trace, &TraceParams::photons).
template <class... Members>
struct Path {
  std::tuple<Members...> members;
  template <class Point>
  decltype(auto) field(Point& p) const {
    return std::apply([&](auto... m) -> decltype(auto) { return param_detail::follow(p, m...); },
                      members);
  }
};
template <class... Members>
Path<Members...> at(Members... members) {
  return {std::make_tuple(members...)};
}

// A string parameter whose field is what `parse` makes of it (an enum);
// `name` gives the default back as text.
template <class Inner, class Parse, class Name>
struct Named {
  Inner inner;
  Parse parse;
  Name name;
  template <class Point>
  decltype(auto) field(Point& p) const {
    return param_detail::field_of(inner, p);
  }
};
template <class Inner, class Parse, class Name>
auto named(Inner inner, Parse parse, Name name) {
  return Named<Inner, Parse, Name>{inner, parse, name};
}

// A field whose value `none` means "none" (EstimateParams::max_dist 0: the
// scene's default radius); giving that value is a ParamError with `detail`.
template <class Inner, class T>
struct NoneIs {
  Inner inner;
  T none;
  const char* detail;
  template <class Point>
  decltype(auto) field(Point& p) const {
    return param_detail::field_of(inner, p);
  }
};
template <class Inner, class T>
auto none_is(Inner inner, T none, const char* detail) {
  return NoneIs<Inner, T>{inner, none, detail};
}

// The sweep's default where it differs from the field's initializer.
template <class T>
struct SweepDefault {
  T value;
};
template <class T>
SweepDefault<T> sweep_default(T value) {
  return {value};
}

namespace param_detail {

// What a table entry needs of its binding, type-erased.
template <class Point>
struct Bound {
  ParamType type = ParamType::text;
  bool takes_none = false;
  std::function<void(Point&, const ParamValue&, const std::string& name)> set;
  std::function<ParamValue(Point&)> get;
};

template <class Point, class... Ms>
Bound<Point> bind_param(const Path<Ms...>& path) {
  using Field = std::remove_reference_t<decltype(path.field(std::declval<Point&>()))>;
  Bound<Point> b;
  b.type = Conv<Field>::type;
  b.takes_none = Conv<Field>::takes_none;
  b.set = [path](Point& p, const ParamValue& v, const std::string& name) {
    path.field(p) = Conv<Field>::from(v, name);
  };
  b.get = [path](Point& p) { return Conv<Field>::to(path.field(p)); };
  return b;
}

template <class Point, class T, class C>
Bound<Point> bind_param(T C::*member) {
  return bind_param<Point>(at(member));
}

template <class Point, class Inner, class Parse, class Name>
Bound<Point> bind_param(const Named<Inner, Parse, Name>& n) {
  Bound<Point> b;
  b.type = ParamType::text;
  b.set = [n](Point& p, const ParamValue& v, const std::string&) { n.field(p) = n.parse(v.str); };
  b.get = [n](Point& p) { return text_value(n.name(n.field(p))); };
  return b;
}

template <class Point, class Inner, class T>
Bound<Point> bind_param(const NoneIs<Inner, T>& n) {
  using Field = std::remove_reference_t<decltype(n.field(std::declval<Point&>()))>;
  Bound<Point> b;
  b.type = Conv<Field>::type;
  b.takes_none = true;
  b.set = [n](Point& p, const ParamValue& v, const std::string& name) {
    if (v.none) {
      n.field(p) = n.none;
      return;
    }
    const Field f = Conv<Field>::from(v, name);
    if (f == Field(n.none)) throw ParamError(name, n.detail);
    n.field(p) = f;
  };
  b.get = [n](Point& p) {
    return n.field(p) == Field(n.none) ? none_value(Conv<Field>::type)
                                       : Conv<Field>::to(n.field(p));
  };
  return b;
}

}  // namespace param_detail

// A kind's parameters, in CSV column order, bound to the fields of its
// point struct `Point` (default-constructible; its initializers are the
// defaults).
template <class Point>
class ParamTable {
 public:
  struct Entry {
    ParamDef def;
    param_detail::Bound<Point> bound;
    // The name library ParamErrors use for it, where that is not the key.
    Entry called(std::string library) && {
      def.library = std::move(library);
      return std::move(*this);
    }
  };

  template <class Binding>
  static Entry param(const std::string& name, const Binding& binding, ParamRole role,
                     const std::string& doc) {
    Entry e{ParamDef{}, param_detail::bind_param<Point>(binding)};
    e.def.name = name;
    e.def.type = e.bound.type;
    e.def.role = role;
    e.def.doc = doc;
    e.def.takes_none = e.bound.takes_none;
    Point defaults{};
    e.def.default_value = e.bound.get(defaults);
    return e;
  }

  template <class Binding, class T>
  static Entry param(const std::string& name, const Binding& binding, ParamRole role,
                     const std::string& doc, SweepDefault<T> sweep) {
    Entry e = param(name, binding, role, doc);
    Point defaults{};
    using Field = std::remove_reference_t<decltype(param_detail::field_of(binding, defaults))>;
    param_detail::field_of(binding, defaults) = Field(sweep.value);
    ParamValue v = e.bound.get(defaults);
    if (v.text == e.def.default_value.text && v.none == e.def.default_value.none)
      throw std::logic_error("sweep parameter " + name + ": sweep_default equals the field's");
    e.def.cli_default = e.def.default_value;
    e.def.default_value = v;
    return e;
  }

  // The common parameters, bound to SweepCommon (a base of Point).
  static Entry repetitions() {
    Entry e = param("repetitions", &SweepCommon::repetitions, ParamRole::build,
                    "how often every timing is measured (also a top-level key; a build "
                    "parameter, so it can be an axis)");
    e.def.common = true;
    return e;
  }
  static Entry threads() {
    Entry e = param("threads", &SweepCommon::threads, ParamRole::build,
                    "worker threads; 0 (the default): pmlab sweep's --threads, all cores when "
                    "that is 0 (the CSV shows the count used, so a --resume with another count "
                    "reruns the points)");
    e.def.common = true;
    return e;
  }

  ParamTable(std::initializer_list<Entry> entries) {
    for (const Entry& e : entries) {
      for (const ParamDef& d : defs_)
        if (d.name == e.def.name)
          throw std::logic_error("sweep parameter " + e.def.name + " declared twice");
      defs_.push_back(e.def);
      set_.push_back(e.bound.set);
    }
  }

  const std::vector<ParamDef>& defs() const { return defs_; }

  // The point of a parameter set of this table; ParamError naming the
  // parameter (its TOML key) when a value does not fit its field.
  Point read(const Params& p) const {
    if (&p.defs() != &defs_) throw std::logic_error("sweep parameters of another kind");
    Point point{};
    for (size_t i = 0; i < defs_.size(); ++i) set_[i](point, p.values()[i], defs_[i].name);
    return point;
  }

 private:
  std::vector<ParamDef> defs_;
  std::vector<std::function<void(Point&, const ParamValue&, const std::string&)>> set_;
};

// The parameters every kind takes (repetitions, threads), for --describe.
const std::vector<ParamDef>& sweep_common_params();

// ParamError for a bad common parameter: repetitions below 1, threads
// (after 0 became the core count) outside [1, kMaxThreads] of
// base/memory_budget.h. Every kind's check calls it.
void check_common_params(const SweepCommon& p);

// ---- Timings and figures: named fields of the kind's result structs.

struct ColumnDef {
  std::string name;
  std::string doc;  // one line (--describe)
};

// Columns of a struct's fields of type Field, in CSV order.
template <class Struct, class Field>
class ColumnTable {
 public:
  struct Column {
    std::string name;
    Field Struct::*field;
    std::string doc;
  };
  ColumnTable(std::initializer_list<Column> columns) : columns_(columns) {
    for (const Column& c : columns_) defs_.push_back({c.name, c.doc});
  }
  const std::vector<ColumnDef>& defs() const { return defs_; }
  std::vector<Field> values(const Struct& s) const {
    std::vector<Field> out;
    for (const Column& c : columns_) out.push_back(s.*c.field);
    return out;
  }

 private:
  std::vector<Column> columns_;
  std::vector<ColumnDef> defs_;
};

// Seconds per repetition of each timing (empty: does not apply).
template <class Timings>
using TimingTable = ColumnTable<Timings, std::vector<double>>;
// Each figure (nullopt: does not apply, an empty cell).
template <class Figures>
using FigureTable = ColumnTable<Figures, std::optional<double>>;

}  // namespace pmlab
