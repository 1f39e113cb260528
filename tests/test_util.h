// Helpers shared by the test files: where ../shared is, temporary files, and
// running the pmlab binary as a user would.
#pragma once

#include <string>
#include <vector>

namespace pmlab::test {

// The ../shared directory beside the checkout (PMLAB_SHARED overrides), or ""
// when it is absent. Tests that need it call GTEST_SKIP() with a message.
std::string shared_dir();
#define PMLAB_REQUIRE_SHARED(dir)                      \
  const std::string dir = ::pmlab::test::shared_dir(); \
  if (dir.empty()) GTEST_SKIP() << "../shared is absent: skipping real-scene test"

// A fresh directory for this test, removed at exit.
std::string temp_dir();
// Writes text to temp_dir()/name and returns the path.
std::string write_file(const std::string& name, const std::string& text);
// An empty directory temp_dir()/name (emptied if it exists).
std::string fresh_dir(const std::string& name);
// The whole file ("" when it cannot be read).
std::string read_file(const std::string& path);

// A surface query CSV of cornell (builtin_scenes.cpp): points on the floor
// (polygon 0), ceiling 1, back wall 2, green wall 3 and the short block's
// top 5; some with face -1, found by their ray.
std::string cornell_queries();

struct RunResult {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  std::string out, err;
};
// Runs the pmlab binary with these arguments (no shell), capturing both streams.
// `env` entries ("NAME=value") are set on top of this process's environment.
RunResult run_pmlab(const std::vector<std::string>& args, const std::vector<std::string>& env = {});

// A failed run as the CLI contract wants it: no signal, this exit code, the
// message on stderr, nothing on stdout (GoogleTest expectations).
void expect_failure(const RunResult& r, int code, const std::string& message);

// The names in a directory, sorted, each followed by a space ("" when empty):
// what an output directory holds after a run (outputs, stray temporaries).
std::string stray_files(const std::string& dir);

// Starts the pmlab binary in the background (stdout and stderr to files in
// temp_dir()); returns its pid. wait_pmlab reaps it and reads what it wrote.
int spawn_pmlab(const std::vector<std::string>& args, const std::vector<std::string>& env = {});
RunResult wait_pmlab(int pid);

// run_pmlab with stdout opened on `stdout_path` (/dev/full, a FIFO...) instead
// of a capture file (RunResult::out is then "").
RunResult run_pmlab_stdout_to(const std::string& stdout_path, const std::vector<std::string>& args);

}  // namespace pmlab::test
