#include "base/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <sstream>

namespace pmlab {

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

// What the holder wrote: "HOST PID\n" (read through a descriptor of our own:
// the holder keeps writing through its own).
void read_holder(const std::string& path, std::string& host, long& pid) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return;
  char buf[512];
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) return;
  std::istringstream in(std::string(buf, size_t(n)));
  std::string h;
  long p = 0;
  if (in >> h >> p) host = h, pid = p;
}

std::string holder_text(const std::string& host, long pid) {
  return pid > 0 ? "pid " + std::to_string(pid) + " on host " + host : "";
}

}  // namespace

std::string host_name() {
  char buf[HOST_NAME_MAX + 1] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "unknown";
  return buf;
}

FileLockBusy::FileLockBusy(const std::string& path, std::string host, long pid)
    : InputError(path + ": locked by " + (pid > 0 ? holder_text(host, pid) : "another process")),
      host_(std::move(host)),
      pid_(pid) {}

std::string FileLockBusy::holder() const {
  return holder_text(host_, pid_);
}

namespace {

[[noreturn]] void not_regular(const std::string& path, const std::string& what) {
  throw UsageError(path + ": is not a regular file (" + what + "): not using it as a lock file");
}

}  // namespace

FileLock::FileLock(std::string path) : path_(std::move(path)) {
  // The holder removes the file before it unlocks: a lock taken on a file
  // that is no longer (or no longer the same) at `path` is taken again on
  // the one there now.
  bool created = false;  // by this call: the only file an error may remove
  for (;;) {
    // Never through a link, nor blocking on a FIFO or device: what is there
    // must be a regular file before it is written (below) or removed.
    constexpr int kFlags = O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC;
    fd_ = ::open(path_.c_str(), kFlags | O_CREAT | O_EXCL, 0644);
    created = fd_ >= 0;
    if (fd_ < 0 && errno == EEXIST) {
      fd_ = ::open(path_.c_str(), kFlags);
      if (fd_ < 0 && errno == ENOENT) continue;  // removed since: create it again
    }
    if (fd_ < 0 && (errno == ELOOP || errno == EMLINK)) not_regular(path_, "a symbolic link");
    if (fd_ < 0 && errno == EISDIR) not_regular(path_, "a directory");
    if (fd_ < 0) throw InputError(path_ + ": cannot create the lock file (" + errno_text() + ")");
    struct stat held {};
    if (::fstat(fd_, &held) != 0 || !S_ISREG(held.st_mode)) {
      ::close(fd_);
      fd_ = -1;
      not_regular(path_, "a FIFO, device or socket");
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;  // the file is the holder's now, even when this call made it
      ::close(fd_);
      fd_ = -1;
      if (e == EINTR) continue;
      if (e != EWOULDBLOCK) throw InputError(path_ + ": cannot lock (" + std::strerror(e) + ")");
      std::string host;
      long pid = 0;
      read_holder(path_, host, pid);
      throw FileLockBusy(path_, host, pid);
    }
    struct stat now {};
    if (::stat(path_.c_str(), &now) == 0 && held.st_dev == now.st_dev && held.st_ino == now.st_ino)
      break;
    ::close(fd_);
    fd_ = -1;
  }
  const std::string text = host_name() + " " + std::to_string(long(::getpid())) + "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, text.data(), text.size(), 0) != ssize_t(text.size())) {
    const std::string why = errno_text();
    if (created) ::unlink(path_.c_str());
    ::close(fd_);
    throw InputError(path_ + ": cannot write the lock file (" + why + ")");
  }
}

FileLock::~FileLock() {
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace pmlab
