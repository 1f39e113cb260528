#include "base/output_path.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

#include "base/error.h"

namespace fs = std::filesystem;

namespace pmlab {

namespace {

constexpr int kMaxLinks = 40;  // as the kernel's own limit (ELOOP)

InputError cannot_write(const std::string& path, int err) {
  return InputError(path + ": cannot write (" + std::strerror(err) + ")");
}

const char* kind_name(mode_t mode) {
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

std::string parent_of(const std::string& name) {
  const fs::path parent = fs::path(name).parent_path();
  return parent.empty() ? "." : parent.string();
}

// The real directory `name` is in ("" when there is none).
std::string real_parent(const std::string& name) {
  char real[PATH_MAX];
  return ::realpath(parent_of(name).c_str(), real) ? real : "";
}

// A name in /proc (reached as /dev/stdout, /dev/fd/1, ...): /proc/<pid>/fd
// names open descriptors, whose "links" may not even be paths ("pipe:[123]").
bool in_proc(const std::string& name) {
  return real_parent(name).rfind("/proc/", 0) == 0;
}

// What the link `name` points to, relative to its directory; "" on failure.
std::string link_text(const std::string& name) {
  std::string text(PATH_MAX, '\0');
  const ssize_t n = ::readlink(name.c_str(), text.data(), text.size());
  if (n <= 0) return "";
  text.resize(size_t(n));
  if (text[0] == '/') return text;
  const fs::path parent = fs::path(name).parent_path();
  return parent.empty() ? text : (parent / text).string();
}

std::string read_link(const std::string& path, const std::string& name) {
  std::string text = link_text(name);
  if (text.empty()) throw cannot_write(path, errno);
  return text;
}

// The descriptor of this process that `path` names through its links
// (/dev/stdout -> /proc/self/fd/1: 1), or -1.
int own_descriptor(const std::string& path) {
  const std::string fd_dir = "/proc/" + std::to_string(::getpid()) + "/fd";
  std::string name = path;
  for (int hop = 0; hop <= kMaxLinks && !name.empty(); ++hop) {
    if (real_parent(name) == fd_dir) {
      const std::string digits = fs::path(name).filename().string();
      char* end = nullptr;
      const long fd = std::strtol(digits.c_str(), &end, 10);
      return !digits.empty() && *end == '\0' && fd >= 0 && fd <= INT_MAX ? int(fd) : -1;
    }
    struct stat l {};
    if (::lstat(name.c_str(), &l) != 0 || !S_ISLNK(l.st_mode)) return -1;
    name = link_text(name);
  }
  return -1;
}

std::optional<struct stat> stat_of(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return st;
}

bool same_file(const struct stat& a, const struct stat& b) {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

}  // namespace

OutputTarget resolve_output(const std::string& path) {
  OutputTarget t{path, path};
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (!exists && errno != ENOENT) throw cannot_write(path, errno);
  if (exists) {
    if (S_ISDIR(st.st_mode)) throw UsageError(path + ": is a directory");
    // This process's own descriptor is written whatever it is (stdout may be
    // a socket under systemd or socat).
    t.fd = own_descriptor(path);
    if (t.fd < 0 && !S_ISREG(st.st_mode) && !S_ISCHR(st.st_mode) && !S_ISFIFO(st.st_mode))
      throw UsageError(path + ": is " + kind_name(st.st_mode) +
                       ": pmlab writes to a regular file, a character device or a FIFO");
    if (t.fd >= 0 || !S_ISREG(st.st_mode)) {
      t.mode = OutputMode::direct;
      return t;
    }
  }
  // A regular file or nothing yet: follow the links to the name to replace.
  std::string name = path;
  for (int hop = 0;; ++hop) {
    if (in_proc(name)) {
      if (!exists) throw cannot_write(path, ENOENT);
      t.mode = OutputMode::direct;
      t.truncate = true;
      return t;
    }
    struct stat l {};
    if (::lstat(name.c_str(), &l) != 0) {
      if (errno != ENOENT) throw cannot_write(path, errno);
      if (hop > 0)
        throw UsageError(path + ": is a dangling symbolic link (to " + name +
                         "): not writing through it");
      t.target = name;  // a new file
      return t;
    }
    if (!S_ISLNK(l.st_mode)) {
      t.target = name;
      return t;
    }
    if (hop == kMaxLinks) throw cannot_write(path, ELOOP);
    name = read_link(path, name);
  }
}

void check_outputs_are_not_inputs(const std::vector<NamedPath>& outputs,
                                  const std::vector<NamedPath>& inputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& o = outputs[i];
    const std::optional<struct stat> out = stat_of(o.path);
    if (!out || S_ISCHR(out->st_mode)) continue;
    for (size_t j = 0; j < i; ++j) {
      const std::optional<struct stat> other = stat_of(outputs[j].path);
      if (other && same_file(*out, *other))
        throw UsageError(outputs[j].what + " " + outputs[j].path + " and " + o.what + " " + o.path +
                         " are the same file");
    }
    for (const NamedPath& in : inputs) {
      const std::optional<struct stat> s = stat_of(in.path);
      if (s && same_file(*out, *s))
        throw UsageError(o.what + " " + o.path + " is also the input " + in.what +
                         (in.path == o.path ? "" : " (" + in.path + ")"));
    }
  }
}

}  // namespace pmlab
