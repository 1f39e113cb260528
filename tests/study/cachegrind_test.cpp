// The cachegrind runner (src/cachegrind.h) and the `cachesim` sweep kind
// through pmlab sweep. Tests that run valgrind skip when it is absent; all of
// them together take well under 30 s.
#include "study/cachegrind.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>

#include "base/csv.h"
#include "base/error.h"
#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;

// Sets an environment variable for one scope, restoring it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_.c_str(), old_->c_str(), 1);
    else
      ::unsetenv(name_.c_str());
  }

 private:
  std::string name_;
  std::optional<std::string> old_;
};

bool have_valgrind() {
  try {
    find_valgrind();
    return true;
  } catch (const InputError&) {
    return false;
  }
}
#define PMLAB_REQUIRE_VALGRIND() \
  if (!have_valgrind()) GTEST_SKIP() << "valgrind is absent: skipping a cachegrind run"

std::string error_of(const CacheGeometry& g) {
  try {
    check_cache_geometry(g, "llc=X");
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

// Recorded with: valgrind --tool=cachegrind --cache-sim=yes --I1=32768,8,64
// --D1=49152,12,64 --LL=262144,16,64 build/pmlab-cache-kernel --kernel lookup
// --points 2000 --queries 20 --k 10 (trimmed: the header, the first lines per function, the
// summary).
TEST(Cachegrind, ParsesARecordedOutputFile) {
  const CachegrindOutput out =
      read_cachegrind_output(PMLAB_SOURCE_DIR "/tests/fixtures/cachegrind_kernel_lookup.out");
  ASSERT_EQ(out.desc.size(), 3u);
  EXPECT_NE(out.desc[2].find("LL cache:"), std::string::npos);
  EXPECT_NE(out.desc[2].find("262144 B, 64 B, 16-way associative"), std::string::npos);
  const char* events[] = {"Ir", "I1mr", "ILmr", "Dr", "D1mr", "DLmr", "Dw", "D1mw", "DLmw"};
  ASSERT_EQ(out.counts.size(), 9u);
  for (const char* e : events) EXPECT_EQ(out.counts.count(e), 1u) << e;
  EXPECT_GT(cachegrind_count(out.counts, "Ir"), 1000000u);
  // Misses never exceed the accesses, and a lower level never misses more than D1.
  EXPECT_LE(out.counts.at("D1mr"), out.counts.at("Dr"));
  EXPECT_LE(out.counts.at("DLmr"), out.counts.at("D1mr"));
  EXPECT_LE(out.counts.at("DLmw"), out.counts.at("D1mw"));
  EXPECT_THROW(cachegrind_count(out.counts, "Bc"), InputError);
}

TEST(Cachegrind, RefusesBadOutputFiles) {
  auto error = [](const std::string& text) {
    std::istringstream in(text);
    try {
      parse_cachegrind_output(in, "x.out");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("desc: x\n").find("x.out: no events: line"), std::string::npos);
  EXPECT_NE(error("events: Ir Dr\n").find("x.out: no summary: line"), std::string::npos);
  EXPECT_NE(error("events: Ir Dr\nsummary: 1\n").find("x.out:2: summary: has 1 counts"),
            std::string::npos);
  EXPECT_NE(error("events: Ir Dr\nsummary: 1 -2\n").find("x.out:2: Dr: '-2' is not a count"),
            std::string::npos);
  std::istringstream ok("events: Ir Dr \nfn=main\n5 3 1\nsummary: 3 1\n");
  EXPECT_EQ(parse_cachegrind_output(ok, "ok").counts.at("Dr"), 1u);
}

TEST(Cachegrind, ChecksGeometriesAsCachegrindDoes) {
  // Accepted by valgrind 3.19 (tried with --LL=...): sets a power of two, sizes need not be.
  for (CacheGeometry g :
       {CacheGeometry{262144, 16, 64}, CacheGeometry{49152, 12, 64}, CacheGeometry{786432, 12, 64},
        CacheGeometry{16777216, 16, 64}, CacheGeometry{32, 1, 16}})
    EXPECT_EQ(error_of(g), "") << cachegrind_option_value(g);
  // Refused by valgrind 3.19 ("Cache set count is not a power of two.", ...).
  EXPECT_EQ(error_of({196608, 16, 64}),
            "llc=X: cachegrind needs a power-of-two number of sets, got 196608 / (16 ways * 64 "
            "bytes) = 192 sets");
  EXPECT_NE(error_of({100000, 16, 64}).find("= 97.6562 sets"), std::string::npos);
  EXPECT_NE(error_of({1024, 32, 64}).find("32 ways of 64-byte lines do not fit in 1024 bytes"),
            std::string::npos);
  // ways * line would wrap to 0 (and divide by it) without the check first.
  EXPECT_NE(error_of({262144, size_t(1) << 58, 64}).find("do not fit"), std::string::npos);
  EXPECT_NE(error_of({262144, 16, 48}).find("llc=X: cachegrind needs a line size that is a power"),
            std::string::npos);
  EXPECT_NE(error_of({262144, 16, 8}).find("at least 16 bytes, got 8"), std::string::npos);
  EXPECT_NE(error_of({262144, 0, 64}).find("at least 1 way"), std::string::npos);  // crashes it
  EXPECT_NE(error_of({64, 1, 64}).find("must exceed the line size"), std::string::npos);
  EXPECT_EQ(cachegrind_option_value({262144, 16, 64}), "262144,16,64");
  // run_cachegrind checks before it looks for valgrind.
  CachegrindRun run;
  run.valgrind = "/nonexistent/valgrind";
  run.caches.ll = {196608, 16, 64};
  run.command = {"/bin/true"};
  EXPECT_THROW(run_cachegrind(run), UsageError);
}

TEST(Cachegrind, SaysHowToInstallAMissingValgrind) {
  const std::string empty = test::fresh_dir("no_valgrind_bin");
  ScopedEnv path("PATH", empty.c_str());
  ScopedEnv override_path("PMLAB_VALGRIND", nullptr);
  try {
    find_valgrind();
    FAIL() << "found a valgrind in an empty PATH";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "valgrind not found: install it with `sudo apt-get install valgrind`");
  }
  CachegrindRun run;
  run.command = {"/bin/true"};
  EXPECT_THROW(run_cachegrind(run), InputError);
  ScopedEnv bad("PMLAB_VALGRIND", (empty + "/valgrind").c_str());
  EXPECT_THROW(find_valgrind(), InputError);
}

TEST(Cachegrind, RunsTheKernelWithTinyArguments) {
  PMLAB_REQUIRE_VALGRIND();
  const std::string tmp = test::fresh_dir("cachegrind_tmp");
  ScopedEnv tmpdir("TMPDIR", tmp.c_str());
  CachegrindRun run;
  run.caches.ll = {262144, 16, 64};
  run.command = {PMLAB_CACHE_KERNEL_BINARY, "--kernel", "balance", "--points", "500"};
  const CachegrindResult r = run_cachegrind(run);
  EXPECT_GT(r.counts.at("Ir"), 0u);
  for (const char* e : {"D1mr", "D1mw", "DLmr", "DLmw"}) EXPECT_GE(r.counts.at(e), 0u) << e;
  EXPECT_NE(r.program_stdout.find("\"kernel\": \"balance\""), std::string::npos)
      << r.program_stdout;
  EXPECT_NE(r.program_stdout.find("\"index\": \"jensen:record=16\""), std::string::npos);
  EXPECT_GT(r.seconds, 0);
  EXPECT_EQ(test::stray_files(tmp), "");  // the private directory is gone
  // A failing program: its message comes back.
  run.command = {PMLAB_CACHE_KERNEL_BINARY, "--kernel", "nope"};
  try {
    run_cachegrind(run);
    FAIL() << "a failing kernel passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("failed (exit 2)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--kernel: expected balance or lookup"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(test::stray_files(tmp), "");
}

// The `cachesim` kind through pmlab sweep.

std::string cachesim_config(const std::string& build) {
  return "name = \"cs\"\nkind = \"cachesim\"\n[fixed]\nkernel = \"lookup\"\npoints = 2000\n"
         "queries = 20\nk = 10\nindex = \"jensen:record=40\"\n[build]\n" +
         build;
}

TEST(CachesimSweep, SmallerCachesMissMore) {
  PMLAB_REQUIRE_VALGRIND();
  // 20,000 records of 40 bytes (800 KB): beyond the small cache, inside the
  // large one. (At 2,000 both hold every record, and the per-query
  // difference of the kernel and setup runs is a miss or two of noise,
  // either sign.)
  std::string config = cachesim_config("llc = [262144, 16777216]\n");
  config.replace(config.find("points = 2000"), 13, "points = 20000");
  const std::string cfg = test::write_file("cachesim/cs.toml", config);
  const std::string out = test::fresh_dir("cachesim_out");
  const test::RunResult r = test::run_pmlab({"sweep", cfg, "--out", out, "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  CsvReader csv(out + "/cs.csv");
  const size_t llc = csv.column("llc"), ll = csv.column("ll_misses"), ir = csv.column("ir");
  const size_t kernel_ll = csv.column("kernel_ll_misses"), sim = csv.column("sim_median_s");
  std::vector<double> misses, kernel_misses, irs;
  std::vector<long> llcs;
  while (csv.next()) {
    llcs.push_back(csv.integer(llc));
    misses.push_back(csv.number(ll));
    kernel_misses.push_back(csv.number(kernel_ll));
    irs.push_back(csv.number(ir));
    EXPECT_GT(csv.number(sim), 0);
  }
  ASSERT_EQ(llcs, (std::vector<long>{262144, 16777216}));
  EXPECT_GE(misses[0], misses[1]);
  EXPECT_GE(kernel_misses[0], kernel_misses[1]);
  EXPECT_GT(irs[0], 100);     // instructions per 10-NN query
  EXPECT_EQ(irs[0], irs[1]);  // the same work, other caches
}

TEST(CachesimSweep, RefusesABadGeometryBeforeAnyRow) {
  const std::string cfg =
      test::write_file("cachesim/bad.toml", cachesim_config("llc = [262144, 196608]\n"));
  const std::string out = test::fresh_dir("cachesim_bad");
  test::expect_failure(test::run_pmlab({"sweep", cfg, "--out", out}), 2,
                       "bad.toml:10: llc = 196608: with llc_ways = 16, line = 64: cachegrind "
                       "needs a power-of-two number of sets, got 196608 / (16 ways * 64 bytes) = "
                       "192 sets (point ");
  test::expect_failure(test::run_pmlab({"sweep", cfg, "--out", out}), 2, "= 192 sets");
  EXPECT_EQ(test::stray_files(out), "");
  const std::string embree = test::write_file(
      "cachesim/embree.toml", "name = \"cs\"\nkind = \"cachesim\"\n[build]\nindex = \"embree\"\n");
  test::expect_failure(test::run_pmlab({"sweep", embree, "--out", out}), 2,
                       "pmlab-cache-kernel holds every back end but embree");
}

TEST(CachesimSweep, SaysWhatIsMissing) {
  const std::string cfg = test::write_file("cachesim/miss.toml", cachesim_config("llc = 262144\n"));
  const std::string out = test::fresh_dir("cachesim_missing");
  {
    ScopedEnv no_valgrind("PMLAB_VALGRIND", "/nonexistent/valgrind");
    test::expect_failure(test::run_pmlab({"sweep", cfg, "--out", out}), 1,
                         "PMLAB_VALGRIND=/nonexistent/valgrind: not an executable file");
  }
  {
    const std::string empty = test::fresh_dir("cachesim_empty_path");
    ScopedEnv path("PATH", empty.c_str());
    ScopedEnv override_path("PMLAB_VALGRIND", nullptr);
    test::expect_failure(test::run_pmlab({"sweep", cfg, "--out", out}), 1,
                         "valgrind not found: install it with `sudo apt-get install valgrind`");
  }
  if (have_valgrind()) {
    ScopedEnv kernel("PMLAB_CACHE_KERNEL", "/nonexistent/kernel");
    test::expect_failure(test::run_pmlab({"sweep", cfg, "--out", out}), 1,
                         "`cmake --build build --target pmlab-cache-kernel`");
  }
  // Nothing half-written: no header-only CSV, no JSON.
  EXPECT_TRUE(fs::is_empty(out)) << out;
}

}  // namespace
}  // namespace pmlab
