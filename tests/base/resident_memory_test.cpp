// The uniform memory measurement: read from recorded smaps_rollup files, and
// on this process an allocation that is touched shows up whole.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "base/resident_memory.h"
#include "test_util.h"

namespace pmlab {
namespace {

TEST(ResidentMemory, ReadsTheAnonymousFigureOfARecordedFile) {
  const std::string path = test::write_file("smaps/rollup",
                                            "5563ea070000-7ffdc88bb000 ---p 00000000 00:00 0  "
                                            "[rollup]\nRss:                1772 kB\n"
                                            "Pss_Anon:            112 kB\nAnonymous:          "
                                            " 3112 kB\nAnonHugePages:         0 kB\n");
  EXPECT_EQ(resident_anonymous_bytes(path), size_t(3112) * 1024);
  EXPECT_EQ(resident_anonymous_bytes(test::write_file("smaps/none", "Rss: 10 kB\n")), std::nullopt);
  EXPECT_EQ(resident_anonymous_bytes(test::write_file("smaps/bad", "Anonymous: kB\n")),
            std::nullopt);
  EXPECT_EQ(resident_anonymous_bytes(test::temp_dir() + "/smaps/missing"), std::nullopt);
}

TEST(ResidentMemory, ReadsThePeakOfARecordedStatusFile) {
  const std::string path = test::write_file(
      "status/self", "Name:\tpmlab\nVmPeak:\t  900 kB\nVmHWM:\t    5120 kB\nVmRSS:\t 4000 kB\n");
  EXPECT_EQ(peak_resident_bytes(path), size_t(5120) * 1024);
  EXPECT_EQ(peak_resident_bytes(test::write_file("status/none", "VmRSS: 10 kB\n")), std::nullopt);
  // This process's own: at least what it holds now.
  const std::optional<size_t> peak = peak_resident_bytes();
  ASSERT_TRUE(peak);
  EXPECT_GE(*peak, resident_anonymous_bytes().value_or(0));
}

// Not under AddressSanitizer: its allocator keeps freed memory in quarantine
// (resident) and malloc_trim does not reach it.
#if defined(__SANITIZE_ADDRESS__)
#define PMLAB_ASAN_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PMLAB_ASAN_ALLOCATOR 1
#endif
#endif

TEST(ResidentMemory, ATouchedAllocationIsMeasuredAndAFreedOneIsNot) {
#ifdef PMLAB_ASAN_ALLOCATOR
  GTEST_SKIP() << "AddressSanitizer's allocator quarantines what is freed";
#endif
  if (!trimmed_resident_anonymous_bytes()) GTEST_SKIP() << "no /proc/self/smaps_rollup here";
  constexpr size_t kBytes = size_t(64) << 20;
  std::unique_ptr<char[]> kept;
  const std::optional<size_t> grown = resident_growth([&] {
    kept.reset(new char[kBytes]);
    std::memset(kept.get(), 1, kBytes);
    std::unique_ptr<char[]> temporary(new char[kBytes]);
    std::memset(temporary.get(), 2, kBytes);
  });
  ASSERT_TRUE(grown.has_value());
  // The kept 64 MiB, give or take what the allocator and other threads move.
  EXPECT_GT(*grown, kBytes - (size_t(4) << 20));
  EXPECT_LT(*grown, kBytes + (size_t(8) << 20));
  EXPECT_EQ(kept[kBytes - 1], 1);
}

}  // namespace
}  // namespace pmlab
