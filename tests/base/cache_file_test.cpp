// The disk caches' shared container (base/cache_file.h): what is written
// reads back, byte for byte in the documented layout; a file of another kind
// or key, truncated, oversized or tampered with is refused with its reason; a
// directory in the entry's place and a missing file are told apart.
#include "base/cache_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "base/error.h"
#include "base/fnv1a.h"
#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;
using test::read_file;

const std::string kSummary = "key=00000000deadbeef version=1 n=3";
const std::string kPayload("\x01\n\x00#x=y\xff z", 10);

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

struct Read {
  std::optional<CacheEntry> entry;
  CacheFileState state = CacheFileState::valid;
  std::string why;
};

Read read(const std::string& path, const std::string& kind = "test",
          const std::string& summary = kSummary) {
  Read r;
  r.entry = read_cache_file(path, kind, summary, r.state, r.why);
  return r;
}

// A stored entry and its bytes.
std::string stored(const std::string& dir) {
  const std::string path = dir + "/e.test";
  write_cache_file(path, "test", kSummary, {{"count", "3"}, {"seconds", "0.5"}}, kPayload);
  return path;
}

TEST(CacheFile, RoundTripInTheDocumentedLayout) {
  const std::string dir = test::fresh_dir("cache_file_round") + "/a/b";  // created
  const std::string path = stored(dir);
  Fnv1a h;
  h.add(kPayload.data(), kPayload.size());
  EXPECT_EQ(read_file(path), "# pmlab-test " + kSummary +
                                 "\n# count=3 seconds=0.5 payload_bytes=10 payload_fnv=" +
                                 hex(h.value()) + "\n" + kPayload);
  EXPECT_EQ(test::stray_files(dir), "e.test ");  // no temporary left

  Read r = read(path);
  ASSERT_TRUE(r.entry) << r.why;
  EXPECT_EQ(r.state, CacheFileState::valid);
  EXPECT_EQ(r.entry->payload, kPayload);
  EXPECT_EQ(r.entry->figures.at("count"), "3");
  EXPECT_EQ(r.entry->figures.at("seconds"), "0.5");
  EXPECT_EQ(r.entry->figures.at("payload_bytes"), "10");

  // An empty payload and no figures of its own.
  write_cache_file(path, "test", kSummary, {}, "");
  r = read(path);
  ASSERT_TRUE(r.entry) << r.why;
  EXPECT_EQ(r.entry->payload, "");
  EXPECT_EQ(r.entry->figures.size(), 2u);
}

TEST(CacheFile, AnotherKindOrKeyIsRefused) {
  const std::string path = stored(test::fresh_dir("cache_file_key"));
  Read r = read(path, "test", "key=00000000deadbeef version=2 n=3");
  EXPECT_FALSE(r.entry);
  EXPECT_EQ(r.state, CacheFileState::invalid);
  EXPECT_EQ(r.why, "its key line differs");
  // A summary that is a prefix of the file's is another key too.
  EXPECT_EQ(read(path, "test", "key=00000000deadbeef").why, "its key line differs");
  EXPECT_EQ(read(path, "reference").why, "not a reference cache file");
  write_bytes(path, "no newline at all");
  EXPECT_EQ(read(path).why, "not a test cache file");
}

TEST(CacheFile, TruncatedOversizedOrTamperedPayloadsAreRefused) {
  const std::string path = stored(test::fresh_dir("cache_file_payload"));
  const std::string bytes = read_file(path);

  write_bytes(path, bytes.substr(0, bytes.size() - 1));
  Read r = read(path);
  EXPECT_FALSE(r.entry);
  EXPECT_EQ(r.state, CacheFileState::invalid);
  EXPECT_EQ(r.why, "truncated or oversized: 9 payload bytes, 10 expected");

  write_bytes(path, bytes + "!");
  EXPECT_EQ(read(path).why, "truncated or oversized: 11 payload bytes, 10 expected");

  std::string tampered = bytes;
  tampered[tampered.size() - 2] ^= 0x01;
  write_bytes(path, tampered);
  r = read(path);
  EXPECT_FALSE(r.entry);
  EXPECT_EQ(r.why, "the payload's hash differs (tampered with?)");

  // The header cut inside the figures line, and a figures line without sizes.
  write_bytes(path, bytes.substr(0, bytes.find('\n') + 5));
  EXPECT_EQ(read(path).why, "truncated header");
  write_bytes(path, "# pmlab-test " + kSummary + "\n# count=3 payload_bytes=-10\n" + kPayload);
  EXPECT_EQ(read(path).why, "unparsable figures line");
}

TEST(CacheFile, ADirectoryAndAMissingFileAreToldApart) {
  const std::string dir = test::fresh_dir("cache_file_kinds");
  Read r = read(dir + "/absent.test");
  EXPECT_FALSE(r.entry);
  EXPECT_EQ(r.state, CacheFileState::missing);

  fs::create_directory(dir + "/d.test");
  r = read(dir + "/d.test", "ground-truth");
  EXPECT_FALSE(r.entry);
  EXPECT_EQ(r.state, CacheFileState::not_a_file);
  EXPECT_EQ(r.why,
            "the ground-truth cache entry is a directory, not a file (remove it, or run with "
            "--no-cache or another --cache-dir)");
}

TEST(CacheFile, WritesThatCannotSucceedThrowAndLeaveNothing) {
  const std::string dir = test::fresh_dir("cache_file_write");
  write_bytes(dir + "/plain", "x");  // a file where the directory should be
  EXPECT_THROW(write_cache_file(dir + "/plain/e.test", "test", kSummary, {}, kPayload), InputError);
  // Figures that would not read back as written.
  EXPECT_THROW(write_cache_file(dir + "/e.test", "test", kSummary, {{"a", "b c"}}, ""),
               std::logic_error);
  EXPECT_THROW(write_cache_file(dir + "/e.test", "test", "a\nb", {}, ""), std::logic_error);
  EXPECT_EQ(test::stray_files(dir), "plain ");
}

TEST(CacheFile, FieldsHexAndIntegers) {
  const auto f = fields("# a=1 b=x=y word c= a=2");
  EXPECT_EQ(f.size(), 3u);
  EXPECT_EQ(f.at("a"), "2");
  EXPECT_EQ(f.at("b"), "x=y");
  EXPECT_EQ(f.at("c"), "");
  EXPECT_EQ(fields("k=7").at("k"), "7");

  EXPECT_EQ(hex(0x1234abcdull), "000000001234abcd");
  EXPECT_EQ(hex(~0ull), "ffffffffffffffff");

  uint64_t v = 0;
  EXPECT_TRUE(parse_u64("0", v));
  EXPECT_EQ(v, 0u);
  EXPECT_TRUE(parse_u64("18446744073709551615", v));
  EXPECT_EQ(v, ~0ull);
  for (const char* bad : {"", "-1", "+1", " 1", "1 ", "1x", "0x10", "18446744073709551616"})
    EXPECT_FALSE(parse_u64(bad, v)) << bad;
}

}  // namespace
}  // namespace pmlab
