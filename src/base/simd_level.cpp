#include "base/simd_level.h"

#include <cstdlib>

#include "base/enum_names.h"
#include "base/error.h"

namespace pmlab {

namespace {
const EnumName<SimdLevel> kSimdNames[] = {
    {SimdLevel::scalar, "scalar"}, {SimdLevel::avx2, "avx2"}, {SimdLevel::avx512, "avx512"}};

std::string level_list(const std::vector<SimdLevel>& levels) {
  std::string s;
  for (SimdLevel l : levels) s += (s.empty() ? "" : ", ") + std::string(simd_level_name(l));
  return s;
}
}  // namespace

const char* simd_level_name(SimdLevel level) {
  return enum_name(kSimdNames, level);
}

SimdLevel parse_simd_level(const std::string& text, const std::string& param) {
  if (auto l = enum_value(kSimdNames, text)) return *l;
  throw ParamError(param,
                   ": unknown SIMD level '" + text + "' (known: " + enum_list(kSimdNames) + ")");
}

SimdFeatures cpu_simd_features() {
  SimdFeatures f;
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  f.avx2 = __builtin_cpu_supports("avx2");
  f.fma = __builtin_cpu_supports("fma");
  f.avx512f = __builtin_cpu_supports("avx512f");
  f.avx512vl = __builtin_cpu_supports("avx512vl");
#endif
  return f;
}

std::vector<SimdLevel> supported_simd_levels(const SimdFeatures& cpu) {
  std::vector<SimdLevel> levels = {SimdLevel::scalar};
  if (cpu.avx2 && cpu.fma) {
    levels.push_back(SimdLevel::avx2);
    if (cpu.avx512f && cpu.avx512vl) levels.push_back(SimdLevel::avx512);
  }
  return levels;
}

SimdLevel choose_simd_level(const std::optional<std::string>& pinned, const SimdFeatures& cpu) {
  const std::vector<SimdLevel> levels = supported_simd_levels(cpu);
  if (!pinned) return levels.back();
  const auto level = enum_value(kSimdNames, *pinned);
  if (!level)
    throw UsageError("PMLAB_SIMD=" + *pinned +
                     ": unknown SIMD level (known: " + enum_list(kSimdNames) + ")");
  for (SimdLevel l : levels)
    if (l == *level) return l;
  throw UsageError("PMLAB_SIMD=" + *pinned + ": this CPU lacks it (it has " + level_list(levels) +
                   ")");
}

SimdLevel default_simd_level() {
  const char* env = std::getenv("PMLAB_SIMD");
  // Read on every call: cheap next to a build, and a test may set it.
  return choose_simd_level(env && *env ? std::optional<std::string>(env) : std::nullopt,
                           cpu_simd_features());
}

std::vector<SimdLevel> cpu_simd_levels() {
  return supported_simd_levels(cpu_simd_features());
}

}  // namespace pmlab
