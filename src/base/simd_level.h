// The SIMD instruction sets a kernel may use, chosen at run time: the binaries
// are built for the x86-64 baseline (SSE2), and a kernel built for AVX2 or
// AVX-512 (indexes/bucketkd_*.cpp) is called only when the CPU has it.
// PMLAB_SIMD=scalar|avx2|avx512 pins the level (valgrind hides AVX-512, so
// cachegrind runs pin avx2); otherwise the widest the CPU has is used.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace pmlab {

enum class SimdLevel { scalar, avx2, avx512 };

const char* simd_level_name(SimdLevel level);
// ParamError naming `param` for an unknown name.
SimdLevel parse_simd_level(const std::string& text, const std::string& param = "simd");

// What a CPU offers, as CPUID reports it: injectable, so that the choice is
// testable for CPUs this machine is not.
struct SimdFeatures {
  bool avx2 = false, fma = false;          // AVX2 and FMA3 (x86-64-v3's vector part)
  bool avx512f = false, avx512vl = false;  // the AVX-512 subsets the kernels use
};
SimdFeatures cpu_simd_features();  // this CPU's

// The levels `cpu` can run, narrowest first; scalar always.
std::vector<SimdLevel> supported_simd_levels(const SimdFeatures& cpu);

// The level to use: `pinned` (PMLAB_SIMD's value) when given, else the
// widest supported. UsageError naming PMLAB_SIMD for an unknown name or a
// level the CPU lacks (the levels it has are listed).
SimdLevel choose_simd_level(const std::optional<std::string>& pinned, const SimdFeatures& cpu);

// This process's: PMLAB_SIMD and this CPU, read once.
SimdLevel default_simd_level();
std::vector<SimdLevel> cpu_simd_levels();

}  // namespace pmlab
