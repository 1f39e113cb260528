#include "study/cachegrind.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/error.h"
#include "base/stopwatch.h"

extern char** environ;

namespace pmlab {

namespace fs = std::filesystem;

namespace {

bool power_of_two(size_t v) {
  return v != 0 && (v & (v - 1)) == 0;
}

bool executable_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

// "LL cache: 262144 B, 64 B, 16-way associative", as cachegrind's desc: line says it.
std::string desc_of(const char* which, const CacheGeometry& g) {
  return std::string(which) + " cache:         " + std::to_string(g.size_bytes) + " B, " +
         std::to_string(g.line_bytes) + " B, " + std::to_string(g.ways) + "-way associative";
}

std::string squeeze_spaces(const std::string& s) {
  std::string out;
  for (char c : s)
    if (!(c == ' ' && !out.empty() && out.back() == ' ')) out += c;
  return out;
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The last few lines of a message file, for errors.
std::string tail_lines(const std::string& text, size_t lines) {
  size_t pos = text.size();
  while (pos > 0 && text[pos - 1] == '\n') --pos;
  const size_t end = pos;
  for (size_t n = 0; pos > 0 && n < lines; --pos)
    if (text[pos - 1] == '\n' && ++n == lines) break;
  return text.substr(pos, end - pos);
}

// A private directory removed (with what it holds) when the guard goes.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/pmlab-cachegrind-XXXXXX";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data()))
      throw InputError(pattern + ": cannot create a temporary directory (" + std::strerror(errno) +
                       ")");
    path_ = buf.data();
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

void check_cache_geometry(const CacheGeometry& g, const std::string& name) {
  const std::string at = name + ": ";
  if (g.line_bytes < 16 || !power_of_two(g.line_bytes))
    throw UsageError(at +
                     "cachegrind needs a line size that is a power of two of at least 16 bytes, "
                     "got " +
                     std::to_string(g.line_bytes));
  if (g.ways < 1) throw UsageError(at + "the cache needs at least 1 way, got 0");
  if (g.size_bytes <= g.line_bytes)
    throw UsageError(at + "the cache size (" + std::to_string(g.size_bytes) +
                     " bytes) must exceed the line size (" + std::to_string(g.line_bytes) + ")");
  if (g.ways > g.size_bytes / g.line_bytes)
    throw UsageError(at + std::to_string(g.ways) + " ways of " + std::to_string(g.line_bytes) +
                     "-byte lines do not fit in " + std::to_string(g.size_bytes) + " bytes");
  const size_t set_bytes = g.ways * g.line_bytes;
  const std::string sets_expr = std::to_string(g.size_bytes) + " / (" + std::to_string(g.ways) +
                                " ways * " + std::to_string(g.line_bytes) + " bytes)";
  if (g.size_bytes % set_bytes != 0) {
    std::ostringstream sets;
    sets.precision(6);
    sets << double(g.size_bytes) / double(set_bytes);
    throw UsageError(at + "cachegrind needs a whole power-of-two number of sets, got " + sets_expr +
                     " = " + sets.str() + " sets");
  }
  const size_t sets = g.size_bytes / set_bytes;
  if (!power_of_two(sets))
    throw UsageError(at + "cachegrind needs a power-of-two number of sets, got " + sets_expr +
                     " = " + std::to_string(sets) + " sets");
}

std::string cachegrind_option_value(const CacheGeometry& g) {
  return std::to_string(g.size_bytes) + "," + std::to_string(g.ways) + "," +
         std::to_string(g.line_bytes);
}

std::string find_valgrind() {
  if (const char* env = std::getenv("PMLAB_VALGRIND"); env && *env) {
    if (!executable_file(env))
      throw InputError(std::string("PMLAB_VALGRIND=") + env + ": not an executable file");
    return env;
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t colon = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, colon - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/valgrind";
    if (executable_file(candidate)) return candidate;
    start = colon + 1;
  }
  throw InputError("valgrind not found: install it with `sudo apt-get install valgrind`");
}

CachegrindOutput parse_cachegrind_output(std::istream& in, const std::string& path) {
  CachegrindOutput out;
  std::vector<std::string> events;
  long events_line = 0, line_no = 0;
  bool summary = false;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto words = [&](size_t from) {
      std::vector<std::string> w;
      std::istringstream s(line.substr(from));
      for (std::string word; s >> word;) w.push_back(word);
      return w;
    };
    if (line.rfind("desc:", 0) == 0) {
      size_t b = line.find_first_not_of(' ', 5);
      out.desc.push_back(b == std::string::npos ? "" : line.substr(b));
    } else if (line.rfind("events:", 0) == 0) {
      if (events_line)
        throw InputError(located(
            path, line_no,
            "a second events: line (the first at line " + std::to_string(events_line) + ")"));
      events = words(7);
      events_line = line_no;
      if (events.empty()) throw InputError(located(path, line_no, "events: names no event"));
    } else if (line.rfind("summary:", 0) == 0) {
      if (!events_line) throw InputError(located(path, line_no, "summary: before events:"));
      const std::vector<std::string> counts = words(8);
      if (counts.size() != events.size())
        throw InputError(located(path, line_no,
                                 "summary: has " + std::to_string(counts.size()) +
                                     " counts for the " + std::to_string(events.size()) +
                                     " events of line " + std::to_string(events_line)));
      for (size_t i = 0; i < counts.size(); ++i) {
        const std::string& c = counts[i];
        if (c.empty() || c.size() > 19 || c.find_first_not_of("0123456789") != std::string::npos)
          throw InputError(located(path, line_no, events[i] + ": '" + c + "' is not a count"));
        out.counts[events[i]] = std::stoull(c);
      }
      summary = true;
    }
  }
  if (in.bad()) throw InputError(path + ": read failed");
  if (!events_line) throw InputError(path + ": no events: line (not a cachegrind output file?)");
  if (!summary) throw InputError(path + ": no summary: line (cachegrind cut short?)");
  return out;
}

CachegrindOutput read_cachegrind_output(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open cachegrind output");
  return parse_cachegrind_output(in, path);
}

uint64_t cachegrind_count(const CachegrindCounts& counts, const std::string& event) {
  auto it = counts.find(event);
  if (it == counts.end())
    throw InputError("cachegrind output: no " + event + " event (was --cache-sim=yes given?)");
  return it->second;
}

CachegrindResult run_cachegrind(const CachegrindRun& run) {
  check_cache_geometry(run.caches.i1, "I1");
  check_cache_geometry(run.caches.d1, "D1");
  check_cache_geometry(run.caches.ll, "LL");
  if (run.command.empty()) throw std::logic_error("run_cachegrind: no command");
  const std::string valgrind = run.valgrind.empty() ? find_valgrind() : run.valgrind;

  TempDir tmp;
  const std::string out_file = tmp.path() + "/cachegrind.out";
  const std::string stdout_file = tmp.path() + "/stdout";
  const std::string stderr_file = tmp.path() + "/stderr";
  const std::string log_file = tmp.path() + "/valgrind.log";
  std::vector<std::string> args = {valgrind,
                                   "--tool=cachegrind",
                                   "--cache-sim=yes",
                                   "--I1=" + cachegrind_option_value(run.caches.i1),
                                   "--D1=" + cachegrind_option_value(run.caches.d1),
                                   "--LL=" + cachegrind_option_value(run.caches.ll),
                                   "--cachegrind-out-file=" + out_file,
                                   "--log-file=" + log_file};
  args.insert(args.end(), run.command.begin(), run.command.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  Stopwatch watch;
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError(valgrind + ": cannot start (" + std::strerror(rc) + ")");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR)
      throw InputError(valgrind + ": waitpid failed (" + std::strerror(errno) + ")");
  CachegrindResult result;
  result.seconds = watch.seconds();
  result.program_stdout = read_whole(stdout_file);

  std::string what;
  for (size_t i = args.size() - run.command.size(); i < args.size(); ++i)
    what += (what.size() ? " " : "") + args[i];
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                              : "signal " + std::to_string(WTERMSIG(status));
    // The program's messages (and valgrind's own before its log opens), then valgrind's log.
    std::string messages = tail_lines(read_whole(stderr_file), 8);
    const std::string log = tail_lines(read_whole(log_file), 8);
    if (!log.empty()) messages += (messages.empty() ? "" : "\n") + log;
    throw InputError("cachegrind run of " + what + " failed (" + how + "):\n" + messages);
  }
  const CachegrindOutput parsed = read_cachegrind_output(out_file);
  const std::pair<const char*, const CacheGeometry*> caches[] = {
      {"I1", &run.caches.i1}, {"D1", &run.caches.d1}, {"LL", &run.caches.ll}};
  for (const auto& [which, g] : caches) {
    const std::string want = squeeze_spaces(desc_of(which, *g));
    bool found = false;
    for (const std::string& d : parsed.desc) found = found || squeeze_spaces(d) == want;
    if (!found)
      throw InputError("cachegrind run of " + what + ": simulated caches differ from '" + want +
                       "' (valgrind changed the geometry?)");
  }
  result.counts = parsed.counts;
  return result;
}

}  // namespace pmlab
