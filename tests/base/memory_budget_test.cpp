// base/memory_budget.h: the size syntax of --max-memory and PMLAB_MAX_MEMORY,
// the headroom rule on an injected MemAvailable, which source wins, and the
// refusal's message (saturated estimates are not quoted as figures).
#include "base/memory_budget.h"

#include <gtest/gtest.h>

#include <cstdint>

#include "base/error.h"

namespace pmlab {
namespace {

constexpr size_t KiB = 1024, MiB = KiB << 10, GiB = MiB << 10;

TEST(MemoryBudget, SizeSyntax) {
  EXPECT_EQ(parse_memory_size("1"), size_t(1));
  EXPECT_EQ(parse_memory_size("123456"), size_t(123456));
  EXPECT_EQ(parse_memory_size("1e9"), size_t(1000000000));
  EXPECT_EQ(parse_memory_size("1.5e3"), size_t(1500));
  EXPECT_EQ(parse_memory_size("512M"), 512 * MiB);
  EXPECT_EQ(parse_memory_size("8G"), 8 * GiB);
  EXPECT_EQ(parse_memory_size("8g"), 8 * GiB);
  EXPECT_EQ(parse_memory_size("2GiB"), 2 * GiB);
  EXPECT_EQ(parse_memory_size("2gib"), 2 * GiB);
  EXPECT_EQ(parse_memory_size("2GB"), 2 * GiB);
  EXPECT_EQ(parse_memory_size("64K"), 64 * KiB);
  EXPECT_EQ(parse_memory_size("1.5G"), 3 * GiB / 2);
  EXPECT_EQ(parse_memory_size("100B"), size_t(100));
  EXPECT_EQ(parse_memory_size("1T"), 1024 * GiB);
  EXPECT_EQ(parse_memory_size("1E"), size_t(1) << 60);  // an exbibyte, not an exponent
  EXPECT_EQ(parse_memory_size("15E"), size_t(15) << 60);
  EXPECT_EQ(parse_memory_size(".5K"), size_t(512));
}

TEST(MemoryBudget, SizeSyntaxRefusals) {
  for (const char* bad :
       {"",    "G",    "-1",  "+1",  " 1",  "1 ",   "1G ",  "0",    "0.5", "1X", "1GiBs",
        "1iB", "0x10", "inf", "nan", "16E", "1e20", "1e30", "1,5G", "1KK", "e9"})
    EXPECT_FALSE(parse_memory_size(bad)) << "'" << bad << "'";
}

TEST(MemoryBudget, MemAvailableOfMeminfo) {
  const std::string meminfo =
      "MemTotal:       32000000 kB\nMemFree:         1000000 kB\n"
      "MemAvailable:   24400000 kB\nBuffers:          100 kB\n";
  EXPECT_EQ(meminfo_available(meminfo), size_t(24400000) * 1024);
  EXPECT_FALSE(meminfo_available("MemTotal: 1000 kB\n"));
  EXPECT_FALSE(meminfo_available(""));
}

TEST(MemoryBudget, HeadroomIsTenPercentOrHalfAGibibyte) {
  // 24.4 GB free: a 24.0 GB request passed before; 10 % headroom refuses it.
  const size_t available = size_t(24400000) * 1024;
  EXPECT_EQ(headroom_limit(available), available - available / 10);
  EXPECT_TRUE(memory_refusal(24000000000, "x", "", make_memory_budget({}, {}, available)));
  // Below 5 GiB the 512 MiB floor applies.
  EXPECT_EQ(headroom_limit(4 * GiB), 4 * GiB - 512 * MiB);
  EXPECT_EQ(headroom_limit(512 * MiB), size_t(0));
  EXPECT_EQ(headroom_limit(100), size_t(0));
  EXPECT_EQ(headroom_limit(0), size_t(0));
}

TEST(MemoryBudget, FlagThenEnvironmentThenAvailable) {
  EXPECT_EQ(make_memory_budget(std::string("1G"), std::string("2G"), 8 * GiB).limit, GiB);
  EXPECT_EQ(make_memory_budget(std::string("1G"), {}, 8 * GiB).source, "--max-memory 1G");
  const MemoryBudget env = make_memory_budget({}, std::string("2G"), 8 * GiB);
  EXPECT_EQ(env.limit, 2 * GiB);
  EXPECT_EQ(env.source, "PMLAB_MAX_MEMORY=2G");
  // An override may exceed what is available: the user said so.
  EXPECT_EQ(make_memory_budget({}, std::string("64G"), GiB).limit, 64 * GiB);
  const MemoryBudget avail = make_memory_budget({}, {}, 8 * GiB);
  EXPECT_EQ(avail.limit, 8 * GiB - 8 * GiB / 10);
  EXPECT_EQ(avail.source, "8.59 GB available less 10 % of headroom");
  EXPECT_EQ(make_memory_budget({}, {}, 2 * GiB).source,
            "2.15 GB available less 512 MiB of headroom");
  EXPECT_EQ(make_memory_budget({}, {}, std::nullopt).limit, SIZE_MAX);
}

TEST(MemoryBudget, BadSourcesNameTheFlagOrTheVariable) {
  try {
    make_memory_budget(std::string("lots"), {}, GiB);
    FAIL() << "no throw";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.param(), "max_memory");
    EXPECT_NE(e.detail().find("'lots' is not a size"), std::string::npos) << e.detail();
  }
  try {
    make_memory_budget({}, std::string("8Q"), GiB);
    FAIL() << "no throw";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("PMLAB_MAX_MEMORY '8Q' is not a size", 0), 0u)
        << e.what();
  }
}

TEST(MemoryBudget, RefusalMessage) {
  const MemoryBudget flag = make_memory_budget(std::string("1G"), {}, std::nullopt);
  EXPECT_FALSE(memory_refusal(GiB, "--n 5", "", flag));  // at the limit fits
  EXPECT_EQ(memory_refusal(2000000000, "--n 5", "40 B per point", flag),
            "--n 5 needs about 2.00 GB (40 B per point), over the limit of 1.07 GB "
            "(--max-memory 1G)");
  const MemoryBudget avail = make_memory_budget({}, {}, 4 * GiB);
  EXPECT_EQ(memory_refusal(4000000000, "--n 5", "", avail),
            "--n 5 needs about 4.00 GB, over the limit of 3.76 GB (4.29 GB available less 512 "
            "MiB of headroom; --max-memory or PMLAB_MAX_MEMORY sets another)");
  // A saturated estimate is not 18.4 EB.
  EXPECT_EQ(memory_refusal(SIZE_MAX, "--n 5", "", flag),
            "--n 5 needs more than 18 EB, over the limit of 1.07 GB (--max-memory 1G)");
}

TEST(MemoryBudget, SaturatingArithmetic) {
  EXPECT_EQ(saturating_bytes(SIZE_MAX / 2, 3), SIZE_MAX);
  EXPECT_EQ(saturating_bytes(10, 4), size_t(40));
  EXPECT_EQ(saturating_add(SIZE_MAX - 1, 2), SIZE_MAX);
  EXPECT_EQ(saturating_add(1, 2), size_t(3));
}

}  // namespace
}  // namespace pmlab
