// run_sweep's guarantees against other writers of its CSV: the lock for the
// whole run, a CSV holding a point twice not resumed, a grid whose points
// repeat (threads = 0 and the core count) written once.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "base/error.h"
#include "base/file_lock.h"
#include "study/environment.h"
#include "study/sweep.h"
#include "test_util.h"

namespace pmlab {
namespace {

const char* kConfig = R"(name = "l"
kind = "index"
repetitions = 1
[fixed]
points = 300
queries = 5
threads = 1
[build]
maps = [1, 3]
[query]
k = [1, 2]
)";

SweepSummary run(const SweepConfig& c, const std::string& dir, bool resume = false) {
  auto kind = make_sweep_kind(c.kind);
  SweepOptions o;
  o.out_dir = dir;
  o.resume = resume;
  return run_sweep(c, *kind, o, environment());
}

TEST(SweepLock, ASecondWriterIsRefusedWhileTheFirstHoldsTheLock) {
  const SweepConfig c = parse_sweep_config(kConfig, "l.toml");
  const std::string dir = test::fresh_dir("sweep_lock_held");
  FileLock held(dir + "/l.csv.lock");  // another sweep of the same CSV
  for (bool resume : {false, true}) {
    try {
      run(c, dir, resume);
      FAIL() << "ran beside another writer";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                dir + "/l.csv: another sweep is writing it (pid " + std::to_string(::getpid()) +
                    " on host " + host_name() + ", lock " + dir +
                    "/l.csv.lock): wait for it to end, or use another --out");
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/l.csv"));
}

TEST(SweepLock, TheLockIsReleasedAndRemovedAfterARun) {
  const SweepConfig c = parse_sweep_config(kConfig, "l.toml");
  const std::string dir = test::fresh_dir("sweep_lock_released");
  EXPECT_EQ(run(c, dir).run, 4u);
  EXPECT_EQ(test::stray_files(dir), "l.csv l.json ");
  EXPECT_EQ(run(c, dir, true).skipped, 4u);
}

TEST(SweepLock, ResumeRefusesACsvHoldingAPointTwice) {
  const SweepConfig c = parse_sweep_config(kConfig, "l.toml");
  const std::string dir = test::fresh_dir("sweep_lock_dup");
  run(c, dir);
  const std::string csv = dir + "/l.csv";
  std::string text = test::read_file(csv);
  const size_t third = text.find('\n', text.find('\n', text.find('\n') + 1) + 1) + 1;
  text += text.substr(text.find('\n') + 1, third - text.find('\n') - 1);  // rows 1-2 again
  std::ofstream(csv, std::ios::binary | std::ios::trunc) << text;
  try {
    run(c, dir, true);
    FAIL() << "resumed a damaged CSV";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(csv + ":6: the same point as line 2 ", 0), 0u)
        << e.what();
  }
  EXPECT_EQ(test::read_file(csv), text);
  // Without --resume, the CSV's rows are refused as before.
  EXPECT_THROW(run(c, dir), UsageError);
}

// threads = [0, N] on an N-core machine holds each point twice: one row each.
TEST(SweepLock, APointTheGridHoldsTwiceIsWrittenOnce) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const SweepConfig c = parse_sweep_config(
      "name = \"t\"\nkind = \"index\"\nrepetitions = 1\n[fixed]\npoints = 300\nqueries = 5\n"
      "[build]\nthreads = [0, " +
          std::to_string(cores) + "]\n",
      "t.toml");
  const std::string dir = test::fresh_dir("sweep_lock_twice");
  EXPECT_EQ(run(c, dir).run, 1u);
  EXPECT_EQ(run(c, dir, true).run, 0u);  // and --resume takes the file
}

}  // namespace
}  // namespace pmlab
