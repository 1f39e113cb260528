// The one memory budget through the CLI (base/memory_budget.h): every
// command and sweep kind that allocates by a request refuses one above the
// budget up front (exit 1, the estimate, the limit and how it was set, no
// output written, an existing output untouched); --max-memory and
// PMLAB_MAX_MEMORY set it (bad values exit 2 naming them); messages name
// the cause (--max-depth) and do not quote saturated figures; a real
// bad_alloc (under ulimit -v) ends in exit 1 and "out of memory", never
// terminate; --threads 1024 neither aborts nor grows memory per thread.
// Every request here is refused or small: no test allocates much.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::RunResult;

// An output that exists before the run, to see that a refusal leaves it.
std::string existing_output(const std::string& name) {
  return test::write_file("memory/" + name, "keep me\n");
}

void expect_untouched(const std::string& path) {
  EXPECT_EQ(test::read_file(path), "keep me\n") << path;
  EXPECT_EQ(test::stray_files(std::filesystem::path(path).parent_path().string()),
            std::filesystem::path(path).filename().string() + " ");
}

TEST(MemoryCli, KnnRandomPointsAreCheckedBeforeTheyAreMade) {
  const std::string out = existing_output("knn/n.csv");
  RunResult r = run_pmlab({"knn", "--index", "brute", "--points", "random:100000000", "--queries",
                           "random:10", "--k", "1", "--out", out, "--max-memory", "1G"});
  expect_failure(r, 1,
                 "pmlab: --points random:100000000 and --queries random:10 needs about 1.20 GB");
  EXPECT_NE(r.err.find("over the limit of 1.07 GB (--max-memory 1G)"), std::string::npos) << r.err;
  expect_untouched(out);
}

TEST(MemoryCli, KnnPointsFileIsCheckedOnceRead) {
  std::string csv = "x,y,z\n";
  for (int i = 0; i < 1000; ++i) csv += "0.5,0.25,0.125\n";
  const std::string points = test::write_file("memory/knn/p.csv", csv);
  // 1000 points and 1000 random queries with --k 1000 kept for --out: 8 MB.
  const std::string out = existing_output("knn/file_out.csv");
  RunResult r = run_pmlab({"knn", "--index", "brute", "--points", points, "--queries",
                           "random:1000", "--k", "1000", "--out", out, "--max-memory", "1M"});
  expect_failure(r, 1, "--queries random:1000 needs about");
  EXPECT_NE(r.err.find("1000 points at 12 B"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_file(out), "keep me\n");
  EXPECT_EQ(run_pmlab({"knn", "--index", "brute", "--points", points, "--queries", "random:10",
                       "--k", "1", "--max-memory", "64G"})
                .exit_code,
            0);
}

TEST(MemoryCli, EnvironmentSetsTheLimitAndTheFlagWins) {
  const std::vector<std::string> knn = {
      "knn", "--index", "brute", "--points", "random:1000", "--queries", "random:10", "--k", "1"};
  RunResult r = run_pmlab(knn, {"PMLAB_MAX_MEMORY=1K"});
  expect_failure(r, 1, "over the limit of 1.02 kB (PMLAB_MAX_MEMORY=1K)");
  std::vector<std::string> flagged = knn;
  flagged.insert(flagged.end(), {"--max-memory", "64G"});
  r = run_pmlab(flagged, {"PMLAB_MAX_MEMORY=1K"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(MemoryCli, BadSizesExit2NamingTheFlagOrTheVariable) {
  const std::vector<std::string> knn = {"knn",       "--index",   "brute", "--points", "random:10",
                                        "--queries", "random:10", "--k",   "1"};
  for (const char* bad : {"lots", "0", "-1G", "8Q", "1e30", "16E"}) {
    std::vector<std::string> args = knn;
    args.insert(args.end(), {"--max-memory", bad});
    RunResult r = run_pmlab(args);
    expect_failure(r, 2, "--max-memory");
    EXPECT_NE(r.err.find("is not a size"), std::string::npos) << bad << ": " << r.err;
  }
  RunResult r = run_pmlab(knn, {"PMLAB_MAX_MEMORY=8Q"});
  expect_failure(r, 2, "pmlab: PMLAB_MAX_MEMORY '8Q' is not a size: expected bytes, or a number");
  // Refused before any work, by every command (here one that needs no memory check).
  expect_failure(run_pmlab({"scene", "--scene", "cornell"}, {"PMLAB_MAX_MEMORY=lots"}), 2,
                 "PMLAB_MAX_MEMORY 'lots' is not a size");
}

TEST(MemoryCli, SamplesN) {
  const std::string out = existing_output("samples/s.csv");
  RunResult r = run_pmlab({"samples", "--scene", "cornell", "--n", "1000000000", "--alpha", "30",
                           "--edge-dist", "0.01", "--out", out, "--max-memory", "1G"});
  expect_failure(r, 1, "pmlab: --n 1000000000 needs about");
  EXPECT_NE(r.err.find("B per point), over the limit of 1.07 GB (--max-memory 1G)"),
            std::string::npos)
      << r.err;
  expect_untouched(out);
  r = run_pmlab({"samples", "--scene", "cornell", "--n", "100", "--alpha", "30", "--edge-dist",
                 "0.01", "--out", test::temp_dir() + "/memory/samples/small.csv", "--max-memory",
                 "64G"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(MemoryCli, RenderAndReferenceImageSize) {
  // 8192 x 8192, the most pixels --width and --height allow: 1.61 GB.
  const std::string out = existing_output("render/r.png");
  RunResult r = run_pmlab({"render", "--scene", "cornell", "--photons", "1000", "--width", "8192",
                           "--height", "8192", "--out", out, "--max-memory", "1G"});
  expect_failure(r, 1, "pmlab: --width 8192 --height 8192 needs about 1.61 GB (24 B per pixel)");
  expect_untouched(out);
  const std::string image = existing_output("reference/r.pfm");
  r = run_pmlab({"reference", "--scene", "cornell", "--image", image, "--paths", "4", "--width",
                 "8192", "--height", "8192", "--max-memory", "1G"});
  expect_failure(r, 1, "pmlab: --width 8192 --height 8192 needs about 3.22 GB (48 B per pixel)");
  expect_untouched(image);
}

TEST(MemoryCli, ReferenceQueriesFile) {
  std::string csv = "x,y,z,nx,ny,nz,face\n";
  for (int i = 0; i < 200; ++i) csv += "0.5,0.5,0,0,0,1,-1\n";
  const std::string queries = test::write_file("memory/reference_q/q.csv", csv);
  const std::string out = existing_output("reference_out/q_out.csv");
  RunResult r = run_pmlab({"reference", "--scene", "cornell", "--queries", queries, "--out", out,
                           "--paths", "4", "--max-memory", "1K"});
  expect_failure(r, 1, "pmlab: --queries " + queries + " (");
  EXPECT_NE(r.err.find("8 B per byte of the file"), std::string::npos) << r.err;
  expect_untouched(out);
}

TEST(MemoryCli, TraceNamesMaxDepthWhenItDrivesTheEstimate) {
  const std::string out = existing_output("trace/t.bin");
  RunResult r = run_pmlab({"trace", "--scene", "cornell", "--photons", "1000", "--max-depth",
                           "100000000", "--out", out, "--max-memory", "1G"});
  expect_failure(r, 1,
                 "pmlab: --max-depth 100000000 needs about 4.00 GB (a path may store up to "
                 "100000001 photons beyond the 1000 asked for, at 40 B per photon)");
  EXPECT_EQ(r.err.find("--photons"), std::string::npos) << r.err;
  expect_untouched(out);
  // --photons still names itself.
  expect_failure(
      run_pmlab({"trace", "--scene", "cornell", "--photons", "1e8", "--max-memory", "1G"}), 1,
      "pmlab: --photons 100000000 needs about 4.00 GB (40 B per photon)");
}

TEST(MemoryCli, SaturatedEstimatesAreNotQuotedAsFigures) {
  RunResult r = run_pmlab({"trace", "--scene", "cornell", "--photons", "1e19"});
  expect_failure(r, 1, "pmlab: --photons 10000000000000000000 needs more than 18 EB (");
  EXPECT_NE(r.err.find("x 40 B overflows 64 bits"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("18.4 EB"), std::string::npos) << r.err;
}

// Every point's memory is checked with its values, before --dry-run lists
// the points and before any runs: the huge value last, after one that would
// run (the old check, made when a build began, wrote the first one's rows).
TEST(MemoryCli, SweepPointsAreCheckedBeforeTheyRun) {
  struct Case {
    const char* name;
    std::string config, message;
  };
  const std::vector<Case> cases = {
      {"i", R"(name = "i"
kind = "index"
repetitions = 1
[fixed]
queries = 10
[build]
points = [1000, 1000000000]
)",
       "points = 1000000000 needs about"},
      {"s", R"(name = "s"
kind = "scene"
repetitions = 1
[fixed]
queries = 10
brute_check = false
[build]
photons = [1000, 1000000000]
)",
       "photons = 1000000000 needs about"},
  };
  for (const Case& c : cases) {
    const std::string cfg =
        test::write_file(std::string("memory/sweep/") + c.name + ".toml", c.config);
    const std::string out = test::temp_dir() + "/memory/sweep/" + c.name + "_out";
    std::filesystem::remove_all(out);
    for (bool dry : {true, false}) {
      std::vector<std::string> args = {"sweep",     cfg, "--out",        out,
                                       "--threads", "1", "--max-memory", "1G"};
      if (dry) args.push_back("--dry-run");
      RunResult r = run_pmlab(args);
      expect_failure(r, 1, c.message);
      EXPECT_NE(r.err.find("(--max-memory 1G"), std::string::npos) << r.err;
      EXPECT_EQ(r.out.find("points of"), std::string::npos) << r.out;  // nothing listed
      EXPECT_FALSE(std::filesystem::exists(out)) << c.name;            // no CSV, no JSON
    }
  }
}

// A scene sweep's refusals name its keys, not the CLI's --max-depth and
// --batch (max_depth and batch are the tracer's defaults in a sweep): a
// path's photons drive a tiny request, the batches in flight a small one.
TEST(MemoryCli, SceneSweepRefusalsNameTheSweepsKeys) {
  const std::string cfg = test::write_file("memory/sweep/keys.toml", R"(name = "k"
kind = "scene"
repetitions = 1
[fixed]
queries = 10
brute_check = false
index = "brute"
[build]
photons = [50, 20000]
)");
  // 151 photons at most, a few KB: refused by the path's photons.
  RunResult r = run_pmlab({"sweep", cfg, "--dry-run", "--threads", "1", "--max-memory", "2K"});
  expect_failure(r, 1, "photons = 50 needs about");
  EXPECT_NE(r.err.find("a path may store up to 101 photons beyond the 50 asked for"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("--max-depth"), std::string::npos) << r.err;
  // The photons fit, the tracer's batches do not.
  r = run_pmlab({"sweep", cfg, "--dry-run", "--threads", "1", "--max-memory", "500K"});
  expect_failure(r, 1, "photons = 50 with the tracer's batches needs about");
  EXPECT_NE(r.err.find("batches in flight"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--batch"), std::string::npos) << r.err;
}

// A command line run by sh under `ulimit -v kib` (address space), stderr kept.
RunResult run_pmlab_limited(long kib, const std::string& args) {
  const std::string err = test::temp_dir() + "/memory_limited.err";
  const std::string command = "ulimit -v " + std::to_string(kib) + " && exec '" +
                              std::string(PMLAB_BINARY) + "' " + args + " >/dev/null 2>'" + err +
                              "'";
  const int status = std::system(("sh -c \"" + command + "\"").c_str());
  RunResult r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.err = test::read_file(err);
  return r;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

TEST(MemoryCli, RealBadAllocIsOutOfMemoryNotTerminate) {
  if (kSanitized) GTEST_SKIP() << "AddressSanitizer cannot run under ulimit -v";
  // The checks bypassed (--max-memory 1E): the allocation itself fails.
  RunResult r =
      run_pmlab_limited(600000,
                        "knn --index brute --points random:200000000 --queries random:10 --k 1 "
                        "--max-memory 1E");
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pmlab: out of memory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("std::bad_alloc"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("terminate"), std::string::npos) << r.err;
  // Inside a TBB task: the answers kept for --out (2000 queries x 40000
  // neighbours, 640 MB) are copied in knn's parallel loop.
  const std::string out = existing_output("oom/n.csv");
  r = run_pmlab_limited(600000,
                        "knn --index brute --points random:40000 --queries random:2000 --k 40000 "
                        "--out '" +
                            out + "' --max-memory 1E");
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pmlab: out of memory"), std::string::npos) << r.err;
  expect_untouched(out);
  // The tracer's reservation.
  r = run_pmlab_limited(600000, "trace --scene cornell --photons 1e8 --max-memory 1E");
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pmlab: out of memory"), std::string::npos) << r.err;
}

TEST(MemoryCli, TracerBatchesInFlightAreInTheEstimate) {
  if (kSanitized) GTEST_SKIP() << "AddressSanitizer cannot run under ulimit -v";
  // --batch 4e9: each batch in flight would hold 4e9 path ends (64 GB) and
  // their photons. Under ulimit, so that a build without the check fails
  // fast instead of allocating.
  RunResult r = run_pmlab_limited(
      1000000, "trace --scene cornell --photons 1000 --batch 4000000000 --max-memory 1G");
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pmlab: --batch 4000000000 needs about 2.82 TB ("), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(" batches in flight at "), std::string::npos) << r.err;
  // 1024 threads asked for on a machine of a few cores: TBB runs as many
  // threads as there are cores, and the batches in flight follow those.
  r = run_pmlab_limited(1000000, "trace --scene cornell --photons 20000 --threads 1024");
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(MemoryCli, SweepThreadsAreBounded) {
  // TBB sizes structures by the threads asked for, and terminates when it
  // cannot allocate them: a point may ask for at most 1024.
  const std::string cfg = test::write_file("memory/sweep/t.toml", R"(name = "t"
kind = "index"
repetitions = 1
[fixed]
points = 1000
queries = 10
[build]
threads = [1, 2000000000]
)");
  RunResult r = run_pmlab({"sweep", cfg, "--dry-run"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("threads = 2000000000: must be at most 1024"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pmlab
