#include "base/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "base/error.h"
#include "base/interrupt_cleanup.h"

namespace pmlab {

namespace {

InputError cannot_write(const std::string& path, int err) {
  return InputError(path + ": cannot write (" + std::strerror(err) + ")");
}

// A new file beside `target` that nobody else has (O_EXCL), registered for
// removal on an interrupt before it exists. Mode 0666 lets the umask decide,
// as for any file the program writes.
int create_temporary(const OutputTarget& t, std::string& temp, int& slot) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    temp = t.target + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
    slot = register_temporary(temp);
    int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    const int err = errno;
    unregister_temporary(slot);
    slot = -1;
    if (err != EEXIST) throw cannot_write(t.path, err);
  }
  throw InputError(t.path + ": cannot create a temporary file beside it");
}

// The device or FIFO itself, or a duplicate of the descriptor the path names;
// no O_CREAT, so that a path replaced since it was looked at is not created
// as a regular file, and checked again once open.
int open_direct(const OutputTarget& t) {
  int fd = t.fd >= 0 ? ::fcntl(t.fd, F_DUPFD_CLOEXEC, 0)
                     : ::open(t.path.c_str(), O_WRONLY | O_CLOEXEC | (t.truncate ? O_TRUNC : 0));
  if (fd < 0) throw cannot_write(t.path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !(t.fd >= 0 || S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) ||
                                 (t.truncate && S_ISREG(st.st_mode)))) {
    ::close(fd);
    throw InputError(t.path + ": changed while being opened");
  }
  return fd;
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : target_(resolve_output(path)), out_(&buf_) {
  fd_ = target_.mode == OutputMode::direct ? open_direct(target_)
                                           : create_temporary(target_, temp_, slot_);
  buf_.attach(fd_);
}

AtomicFile::~AtomicFile() {
  if (!done_) discard();
}

void AtomicFile::commit() {
  if (done_) throw std::logic_error(path() + ": AtomicFile committed twice");
  out_.flush();
  int err = buf_.flush() && out_ ? 0 : (buf_.error() ? buf_.error() : EIO);
  if (::close(fd_) != 0 && err == 0) err = errno;
  fd_ = -1;
  if (err != 0) {
    discard();
    throw InputError(path() + ": write error (" + std::strerror(err) + ")");
  }
  if (!temp_.empty()) {
    if (::rename(temp_.c_str(), target_.target.c_str()) != 0) {
      err = errno;
      discard();
      throw cannot_write(path(), err);
    }
    unregister_temporary(slot_);  // after the rename: the name is gone then
  }
  done_ = true;
}

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  unregister_temporary(slot_);
  slot_ = -1;
  done_ = true;
}

void check_writable(const std::string& path) {
  const OutputTarget t = resolve_output(path);
  if (t.mode == OutputMode::replace) {
    AtomicFile probe(path);
    return;
  }
  if (::access(path.c_str(), W_OK) != 0) throw cannot_write(path, errno);
}

}  // namespace pmlab
