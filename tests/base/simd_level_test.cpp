// The SIMD level chosen from recorded CPU features and PMLAB_SIMD.
#include "base/simd_level.h"

#include <gtest/gtest.h>

#include "base/error.h"

namespace pmlab {
namespace {

const SimdFeatures kBaseline{};
const SimdFeatures kHaswell{true, true, false, false};
const SimdFeatures kZen4{true, true, true, true};

std::string message(const std::optional<std::string>& pinned, const SimdFeatures& cpu) {
  try {
    choose_simd_level(pinned, cpu);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(SimdLevel, WidestUnlessPinned) {
  EXPECT_EQ(choose_simd_level(std::nullopt, kBaseline), SimdLevel::scalar);
  EXPECT_EQ(choose_simd_level(std::nullopt, kHaswell), SimdLevel::avx2);
  EXPECT_EQ(choose_simd_level(std::nullopt, kZen4), SimdLevel::avx512);
  EXPECT_EQ(choose_simd_level("avx2", kZen4), SimdLevel::avx2);
  EXPECT_EQ(choose_simd_level("scalar", kZen4), SimdLevel::scalar);
  // AVX-512 without the AVX2 the kernel also uses (no such CPU, but CPUID
  // can say so under a hypervisor): not offered.
  EXPECT_EQ(supported_simd_levels({false, false, true, true}).size(), 1u);
  // AVX2 without FMA: not x86-64-v3.
  EXPECT_EQ(choose_simd_level(std::nullopt, {true, false, false, false}), SimdLevel::scalar);
}

TEST(SimdLevel, RefusesUnknownAndMissingLevels) {
  EXPECT_EQ(message("avx9", kZen4),
            "PMLAB_SIMD=avx9: unknown SIMD level (known: scalar, avx2, avx512)");
  EXPECT_EQ(message("avx512", kHaswell),
            "PMLAB_SIMD=avx512: this CPU lacks it (it has scalar, avx2)");
  EXPECT_EQ(message("avx2", kBaseline), "PMLAB_SIMD=avx2: this CPU lacks it (it has scalar)");
  EXPECT_THROW(parse_simd_level("sse"), ParamError);
}

TEST(SimdLevel, ThisCpu) {
  const std::vector<SimdLevel> levels = cpu_simd_levels();
  ASSERT_FALSE(levels.empty());
  EXPECT_EQ(levels.front(), SimdLevel::scalar);
}

}  // namespace
}  // namespace pmlab
