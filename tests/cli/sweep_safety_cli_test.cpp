// Sweeps safe against themselves and each other (issue 14): a grid is
// counted before it is enumerated, and enumerated without being held; one
// writer per CSV (a lock naming its holder); a CSV with a point twice is not
// resumed; every axis value is checked before a point is printed or run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace pmlab {
namespace {

namespace fs = std::filesystem;
using test::run_pmlab;

// "[v0, v1, ...]" of n integers from `first`.
std::string int_array(size_t n, long first = 1) {
  std::string s = "[";
  for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + std::to_string(first + long(i));
  return s + "]";
}

// "[\"p0\", \"p1\", ...]" of n strings.
std::string text_array(size_t n, const std::string& prefix) {
  std::string s = "[";
  for (size_t i = 0; i < n; ++i) s += (i ? ", \"" : "\"") + prefix + std::to_string(i) + "\"";
  return s + "]";
}

size_t line_count(const std::string& text) {
  size_t n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

#if defined(__SANITIZE_ADDRESS__)
#define PMLAB_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PMLAB_ASAN 1
#endif
#endif

// The old grid was held in memory: 1.4 KB a point, so a big grid took the
// machine's memory before bad_alloc. Under a 512 MiB address-space limit
// (none under AddressSanitizer, whose shadow memory needs more) such a run
// fails fast instead.
constexpr const char* kMemoryLimit = "ulimit -v 524288; ";

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// run_pmlab under kMemoryLimit (through sh).
test::RunResult run_pmlab_limited(const std::vector<std::string>& args) {
  const std::string base = test::temp_dir() + "/limited";
  std::string cmd;
#ifndef PMLAB_ASAN
  cmd += kMemoryLimit;
#endif
  cmd += quoted(PMLAB_BINARY);
  for (const std::string& a : args) cmd += " " + quoted(a);
  cmd += " < /dev/null > " + base + ".out 2> " + base + ".err; echo $? > " + base + ".rc";
  test::RunResult r;
  if (std::system(cmd.c_str()) != 0) return r;
  const std::string rc = test::read_file(base + ".rc");
  if (rc.empty()) return r;
  r.exit_code = std::stoi(rc);
  r.out = test::read_file(base + ".out");
  r.err = test::read_file(base + ".err");
  return r;
}

// 1000 x 1000 x 1000 points.
std::string billion_config() {
  return "name = \"big\"\nkind = \"index\"\n[build]\nmaps = " + int_array(1000) +
         "\n[query]\nk = " + int_array(1000) + "\nqueries = " + int_array(1000) + "\n";
}

TEST(SweepSafetyCli, AGridAboveAMillionPointsIsRefusedWithItsCount) {
  const std::string cfg = test::write_file("safety/big.toml", billion_config());
  const std::string out = test::temp_dir() + "/big_out";
  for (bool dry : {true, false}) {
    std::vector<std::string> args = {"sweep", cfg, "--out", out};
    if (dry) args.push_back("--dry-run");
    test::RunResult r = run_pmlab_limited(args);
    test::expect_failure(r, 2, cfg + ": the grid has 1000000000 points, more than 1000000");
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
}

// 13 axes of 40 values: 40^13 > 2^64. Counted with overflow checks before
// any value is checked (most of these would be refused).
TEST(SweepSafetyCli, AGridBeyond64BitsIsRefused) {
  std::string text = "name = \"huge\"\nkind = \"index\"\n[build]\n";
  for (const char* key : {"repetitions", "points", "maps", "threads", "seed"})
    text += std::string(key) + " = " + int_array(40) + "\n";
  for (const char* key : {"index", "payload", "locality"})
    text += std::string(key) + " = " + text_array(40, key) + "\n";
  text +=
      "[query]\nindex_query = " + text_array(40, "q") + "\nspread = " + text_array(40, "s") + "\n";
  for (const char* key : {"queries", "k", "max_dist"})
    text += std::string(key) + " = " + int_array(40) + "\n";
  const std::string cfg = test::write_file("safety/huge.toml", text);
  for (bool force : {false, true}) {
    std::vector<std::string> args = {"sweep", cfg, "--dry-run"};
    if (force) args.push_back("--force");
    test::expect_failure(run_pmlab_limited(args), 2,
                         cfg + ": the grid has more than 2^64 - 1 points");
  }
}

// --force lifts the limit, and --dry-run streams the points: 1,001,000 of
// them listed under kMemoryLimit (holding them, as the grid once was, takes
// more than 1.3 GB: bad_alloc).
TEST(SweepSafetyCli, ForcedDryRunStreamsInBoundedMemory) {
#ifdef PMLAB_ASAN
  GTEST_SKIP() << "ulimit -v and AddressSanitizer's shadow memory do not mix";
#else
  const std::string cfg = test::write_file(
      "safety/forced.toml", "name = \"f\"\nkind = \"index\"\n[build]\nmaps = " + int_array(1001) +
                                "\n[query]\nk = " + int_array(1000) + "\n");
  const std::string dir = test::temp_dir();
  const std::string cmd =
      kMemoryLimit +
      ("(" + std::string(PMLAB_BINARY) + " sweep " + cfg + " --dry-run --force --threads 1 2> " +
       dir + "/forced_err; echo $? > " + dir + "/forced_rc) | awk 'NR == 1 { print > \"" + dir +
       "/forced_first\" } { last = $0 } END { print NR; print last }' > " + dir + "/forced_tail");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(test::read_file(dir + "/forced_rc"), "0\n") << test::read_file(dir + "/forced_err");
  EXPECT_EQ(
      test::read_file(dir + "/forced_first").rfind("0: repetitions=3 points=100000 maps=1 ", 0),
      0u);
  const std::string tail = test::read_file(dir + "/forced_tail");
  EXPECT_EQ(tail.rfind("1001001\n1001000 points of 1001000, estimated", 0), 0u) << tail;
#endif
}

const char* kSmall = R"(name = "s"
kind = "index"
repetitions = 1
[fixed]
points = 500
queries = 10
[build]
maps = [1, 2]
[query]
k = [1, 3]
)";

// Holds `path` as another sweep would: locked, with a host and pid in it.
class HeldLock {
 public:
  HeldLock(const std::string& path, const std::string& content) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    EXPECT_GE(fd_, 0);
    EXPECT_EQ(::flock(fd_, LOCK_EX | LOCK_NB), 0);
    EXPECT_EQ(::write(fd_, content.data(), content.size()), ssize_t(content.size()));
  }
  ~HeldLock() { ::close(fd_); }

 private:
  int fd_ = -1;
};

TEST(SweepSafetyCli, ASecondWriterIsRefusedNamingTheHolder) {
  const std::string cfg = test::write_file("safety/s.toml", kSmall);
  const std::string out = test::fresh_dir("safety_locked");
  const std::string csv = out + "/s.csv";
  // A first run, then its rows cut to one, as a sweep still running would leave them.
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(csv + ".lock"));  // released and removed
  std::string text = test::read_file(csv);
  text = text.substr(0, text.find('\n', text.find('\n') + 1) + 1) + "1,500,2,";  // a cut row
  {
    std::ofstream o(csv, std::ios::binary | std::ios::trunc);
    o << text;
  }
  HeldLock held(csv + ".lock", "otherhost 424242\n");
  for (bool resume : {true, false}) {
    std::vector<std::string> args = {"sweep", cfg, "--out", out, "--threads", "1"};
    if (resume) args.push_back("--resume");
    r = run_pmlab(args);
    test::expect_failure(r, 1, csv + ": another sweep is writing it (pid 424242 on host otherhost");
    EXPECT_EQ(test::read_file(csv), text);  // not even the cut row dropped
  }
  // A fresh output beside it: no CSV appears.
  const std::string fresh = test::fresh_dir("safety_locked_fresh");
  HeldLock held2(fresh + "/s.csv.lock", "h2 7\n");
  test::expect_failure(run_pmlab({"sweep", cfg, "--out", fresh, "--threads", "1"}), 1,
                       "pid 7 on host h2");
  EXPECT_EQ(test::stray_files(fresh), "s.csv.lock ");
  // --dry-run takes no lock.
  r = run_pmlab({"sweep", cfg, "--out", out, "--dry-run"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(SweepSafetyCli, AStaleLockFileIsNotALock) {
  const std::string cfg = test::write_file("safety/stale.toml", kSmall);
  const std::string out = test::fresh_dir("safety_stale");
  test::write_file("safety_stale/s.csv.lock", "deadhost 99999\n");  // written, not locked
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(line_count(test::read_file(out + "/s.csv")), 5u);
  EXPECT_EQ(test::stray_files(out), "s.csv s.json ");
}

// The CSV is appended in place: a FIFO there (which the old code blocked on)
// or a dangling link is refused before any work; a link to a file is
// followed and stays a link.
TEST(SweepSafetyCli, TheCsvIsARegularFileOrALinkToOne) {
  const std::string cfg = test::write_file("safety/kinds.toml", kSmall);
  const std::string out = test::fresh_dir("safety_kinds");
  const std::string csv = out + "/s.csv";
  ASSERT_EQ(::mkfifo(csv.c_str(), 0644), 0);
  test::expect_failure(run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"}), 2,
                       csv + ": is not a regular file");
  fs::remove(csv);
  fs::create_symlink("nowhere.csv", csv);
  test::expect_failure(run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"}), 2,
                       csv + ": is a dangling symbolic link");
  EXPECT_FALSE(fs::exists(out + "/nowhere.csv"));
  fs::remove(csv);
  test::write_file("safety_kinds/real.csv", "");
  fs::create_symlink("real.csv", csv);
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(csv));
  EXPECT_EQ(line_count(test::read_file(out + "/real.csv")), 5u);
}

// A refused run leaves the CSV as it was: the old code cut a last row
// without its newline before it checked --resume and the header, so a
// refused run lost that line. With --resume the cut row is dropped and run
// again.
TEST(SweepSafetyCli, ARefusedRunLeavesACutCsvAsItWas) {
  const std::string cfg = test::write_file("safety/cut.toml", kSmall);
  const std::string out = test::fresh_dir("safety_cut");
  const std::string csv = out + "/s.csv";
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string full = test::read_file(csv);
  const size_t second = full.find('\n', full.find('\n') + 1) + 1;
  const std::string cut = full.substr(0, second) + "1,500,2,";  // a header, a row, a cut row
  auto write = [&](const std::string& text) {
    std::ofstream o(csv, std::ios::binary | std::ios::trunc);
    o << text;
  };
  write(cut);
  r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"});
  test::expect_failure(r, 2, csv + ": holds 2 rows already (the last one cut short): --resume");
  EXPECT_EQ(test::read_file(csv), cut);
  // Another sweep's CSV, cut: refused with or without --resume, untouched.
  const std::string other = "a,b\n1,2\n3,";
  write(other);
  for (bool resume : {false, true}) {
    std::vector<std::string> args = {"sweep", cfg, "--out", out, "--threads", "1"};
    if (resume) args.push_back("--resume");
    test::expect_failure(run_pmlab(args), 2, csv + ":1: the header differs from this sweep's");
    EXPECT_EQ(test::read_file(csv), other);
  }
  // Resumed: the cut row dropped, the three other points run.
  write(cut);
  r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1", "--resume"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string after = test::read_file(csv);
  EXPECT_EQ(after.rfind(full.substr(0, second), 0), 0u);
  EXPECT_EQ(line_count(after), 5u);
  EXPECT_EQ(after.find("1,500,2,\n"), std::string::npos) << after;
  EXPECT_EQ(after.back(), '\n');
  EXPECT_EQ(test::stray_files(out), "s.csv s.json ");
}

// Two sweeps at once used to leave every point twice, and --resume took the
// file: now it names the file and the line of the first repeated point.
TEST(SweepSafetyCli, ResumeRefusesACsvWithAPointTwice) {
  const std::string cfg = test::write_file("safety/dup.toml", kSmall);
  const std::string out = test::fresh_dir("safety_dup");
  const std::string csv = out + "/s.csv";
  test::RunResult r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string text = test::read_file(csv);
  const std::string rows = text.substr(text.find('\n') + 1);
  text += rows;  // lines 2-5 again as lines 6-9
  {
    std::ofstream o(csv, std::ios::binary | std::ios::trunc);
    o << text;
  }
  r = run_pmlab({"sweep", cfg, "--out", out, "--threads", "1", "--resume"});
  test::expect_failure(r, 1, csv + ":6: the same point as line 2");
  EXPECT_EQ(test::read_file(csv), text);
  EXPECT_FALSE(fs::exists(csv + ".lock"));
}

// An axis value that cannot run fails --dry-run, and a run before any row:
// the bad value last, after points that would have run.
TEST(SweepSafetyCli, BadAxisValuesFailBeforeAnyRow) {
  const std::string dir = test::temp_dir();
  struct Case {
    const char* name;
    std::string axis;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"builtin", "scene = [\"cornell\", \"nosuchscene\"]", 2,
       ":5: scene = \"nosuchscene\": 'nosuchscene': no such file, and not a built-in scene "
       "(cornell, "},
      {"param", "scene = [\"cornell\", \"furnace:bogus=1\"]", 2,
       ":5: scene = \"furnace:bogus=1\": "},
      {"file", "scene = [\"cornell\", \"" + dir + "/missing.obj\"]", 1,
       ":5: scene: " + dir + "/missing.obj: cannot read the scene (No such file"},
      {"spec", "index = [\"jensen\", \"nanoflann:bogus=1\"]", 2,
       ":5: index = \"nanoflann:bogus=1\": "},
      {"threads", "threads = [1, 1025]", 2, ":5: threads = 1025: must be at most 1024"},
  };
  for (const Case& c : cases) {
    const std::string cfg =
        test::write_file(std::string("safety/bad_") + c.name + ".toml",
                         "name = \"b\"\nkind = \"scene\"\nrepetitions = 1\n[build]\n" + c.axis +
                             "\n[fixed]\nphotons = 200\nqueries = 5\nbrute_check = false\n");
    const std::string out = dir + "/bad_out_" + c.name;
    for (bool dry : {true, false}) {
      std::vector<std::string> args = {"sweep", cfg, "--out", out, "--threads", "1"};
      if (dry) args.push_back("--dry-run");
      test::expect_failure(run_pmlab(args), c.code, cfg + c.message);
      EXPECT_FALSE(fs::exists(out)) << c.name;
    }
  }
  // A missing reference file, in [query].
  const std::string cfg =
      test::write_file("safety/bad_reference.toml",
                       "name = \"b\"\nkind = \"scene\"\nrepetitions = 1\n[fixed]\nphotons = 200\n"
                       "brute_check = false\n[query]\nreference = [\"none\", \"" +
                           dir + "/missing.ref\"]\n");
  test::expect_failure(
      run_pmlab({"sweep", cfg, "--dry-run"}), 1,
      cfg + ":8: reference: " + dir + "/missing.ref: cannot read the reference file");
}

TEST(SweepSafetyCli, AnAxisValueGivenTwiceIsRefused) {
  const std::string cfg = test::write_file(
      "safety/twice.toml", "name = \"t\"\nkind = \"index\"\n[query]\nk = [\n  5,\n  6,\n  5,\n]\n");
  test::expect_failure(run_pmlab({"sweep", cfg, "--dry-run"}), 2,
                       cfg + ":7: [query] k: 5 is given twice (also on line 5)");
}

}  // namespace
}  // namespace pmlab
