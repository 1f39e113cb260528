#include "test_util.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace fs = std::filesystem;

namespace pmlab::test {

std::string shared_dir() {
  const char* env = std::getenv("PMLAB_SHARED");
  fs::path dir = env ? fs::path(env) : fs::path(PMLAB_SHARED_DIR);
  return fs::is_directory(dir / "scenes") ? fs::canonical(dir).string() : std::string();
}

namespace {
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "pmlab-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string fresh_dir(const std::string& name) {
  fs::path dir = fs::path(temp_dir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string temp_dir() {
  static TempDir dir;
  return dir.path.string();
}

std::string write_file(const std::string& name, const std::string& text) {
  fs::path p = fs::path(temp_dir()) / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

namespace {
// Where each spawned run's stdout and stderr go, by pid, until it is reaped.
std::map<int, std::string> g_outputs;
}  // namespace

namespace {
int spawn(const std::vector<std::string>& args, const std::vector<std::string>& env,
          const std::string& stdout_path) {
  static int counter = 0;
  const std::string base = (fs::path(temp_dir()) / ("run" + std::to_string(counter++))).string();
  std::vector<std::string> argv_s{PMLAB_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  // This process's environment, with `env`'s names replaced.
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('=') + 1);
    bool replaced = false;
    for (const std::string& o : env) replaced = replaced || o.rfind(name, 0) == 0;
    if (!replaced) env_s.push_back(entry);
  }
  env_s.insert(env_s.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (stdout_path.empty())
    posix_spawn_file_actions_addopen(&actions, 1, (base + ".out").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  else
    posix_spawn_file_actions_addopen(&actions, 1, stdout_path.c_str(), O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, (base + ".err").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // Default dispositions for the signals tests send: a test run in the
  // background (SIGINT ignored) must still be able to interrupt pmlab.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, s);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  int rc = posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), envp.data());
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv_s[0]);
  g_outputs[int(pid)] = base;
  return int(pid);
}
}  // namespace

int spawn_pmlab(const std::vector<std::string>& args, const std::vector<std::string>& env) {
  return spawn(args, env, "");
}

RunResult run_pmlab_stdout_to(const std::string& stdout_path,
                              const std::vector<std::string>& args) {
  return wait_pmlab(spawn(args, {}, stdout_path));
}

RunResult wait_pmlab(int pid) {
  int status = 0;
  waitpid(pid_t(pid), &status, 0);
  RunResult r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  auto it = g_outputs.find(pid);
  if (it != g_outputs.end()) {
    r.out = read_file(it->second + ".out");
    r.err = read_file(it->second + ".err");
    g_outputs.erase(it);
  }
  return r;
}

RunResult run_pmlab(const std::vector<std::string>& args, const std::vector<std::string>& env) {
  return wait_pmlab(spawn_pmlab(args, env));
}

void expect_failure(const RunResult& r, int code, const std::string& message) {
  EXPECT_EQ(r.signal, 0) << "killed by a signal";
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << "wanted '" << message << "' in: " << r.err;
  EXPECT_TRUE(r.out.empty()) << "stdout: " << r.out;
}

std::string stray_files(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  std::string list;
  for (const std::string& n : names) list += n + " ";
  return list;
}

std::string cornell_queries() {
  return "x,y,z,nx,ny,nz,face\n"
         "278,0,279,0,1,0,0\n"
         "100,0,450,0,1,0,-1\n"
         "150,548.8,150,0,-1,0,1\n"
         "278,274,559.2,0,0,-1,-1\n"
         "0,274,279,1,0,0,3\n"
         "185,165,169,0,1,0,-1\n";
}

}  // namespace pmlab::test
