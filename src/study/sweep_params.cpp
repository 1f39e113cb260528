#include "study/sweep_params.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "base/memory_budget.h"

namespace pmlab {

const char* param_type_name(ParamType type) {
  switch (type) {
    case ParamType::integer:
      return "int";
    case ParamType::number:
      return "float";
    case ParamType::boolean:
      return "bool";
    case ParamType::text:
      return "string";
  }
  return "";
}

const char* param_role_name(ParamRole role) {
  return role == ParamRole::build ? "build" : "query";
}

std::string number_text(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return std::to_string((long long)v);
  for (int precision = 1; precision <= 17; ++precision) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    if (std::strtod(s.str().c_str(), nullptr) == v) return s.str();
  }
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

ParamValue integer_value(long long v) {
  ParamValue p;
  p.type = ParamType::integer;
  p.integer = v;
  p.number = double(v);
  p.text = std::to_string(v);
  return p;
}

ParamValue number_value(double v) {
  ParamValue p;
  p.type = ParamType::number;
  p.number = v;
  p.text = number_text(v);
  return p;
}

ParamValue boolean_value(bool v) {
  ParamValue p;
  p.type = ParamType::boolean;
  p.boolean = v;
  p.text = v ? "true" : "false";
  return p;
}

ParamValue text_value(const std::string& v) {
  ParamValue p;
  p.type = ParamType::text;
  p.str = v;
  p.text = v;
  return p;
}

ParamValue none_value(ParamType type) {
  if (type == ParamType::text) return text_value("none");
  ParamValue p;
  p.type = type;
  p.none = true;
  p.text = "none";
  return p;
}

bool is_none(const ParamDef& def, const ParamValue& v) {
  return v.none || (def.takes_none && def.type == ParamType::text && v.str == "none");
}

namespace param_detail {

double float_as_written(float f) {
  for (int precision = 1; precision <= 9; ++precision) {
    std::ostringstream s;
    s.precision(precision);
    s << f;
    if (std::strtof(s.str().c_str(), nullptr) == f) return std::strtod(s.str().c_str(), nullptr);
  }
  return double(f);
}

}  // namespace param_detail

const ParamValue& Params::get(const std::string& name) const {
  for (size_t i = 0; i < defs_->size(); ++i)
    if ((*defs_)[i].name == name) return values_[i];
  throw std::logic_error("no sweep parameter " + name);
}

void Params::set(const std::string& name, ParamValue value) {
  for (size_t i = 0; i < defs_->size(); ++i)
    if ((*defs_)[i].name == name) {
      values_[i] = std::move(value);
      return;
    }
  throw std::logic_error("no sweep parameter " + name);
}

std::string Params::describe() const {
  std::string s;
  for (size_t i = 0; i < values_.size(); ++i)
    s += (i ? " " : "") + (*defs_)[i].name + "=" + values_[i].text;
  return s;
}

void check_common_params(const SweepCommon& p) {
  if (p.repetitions < 1) throw ParamError("repetitions", " must be at least 1");
  if (p.threads < 1) throw ParamError("threads", " must be at least 1");
  if (p.threads > kMaxThreads)
    throw ParamError("threads", " must be at most " + std::to_string(kMaxThreads));
}

const std::vector<ParamDef>& sweep_common_params() {
  using P = ParamTable<SweepCommon>;
  static const P table = {P::repetitions(), P::threads()};
  return table.defs();
}

}  // namespace pmlab
