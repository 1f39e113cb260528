#include "base/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "base/error.h"

namespace pmlab {

namespace {

InputError cannot_write(const std::string& path, int err) {
  return InputError(path + ": cannot write (" + std::strerror(err) + ")");
}

// A new file beside `path` that nobody else has (O_EXCL). Mode 0666 lets the
// umask decide, as for any file the program writes.
std::string create_temporary(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string temp = path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
    int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return temp;
    }
    if (errno != EEXIST) throw cannot_write(path, errno);
  }
  throw InputError(path + ": cannot create a temporary file beside it");
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) throw InputError(path_ + ": is a directory");
  temp_ = create_temporary(path_);
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    int err = errno;
    discard();
    throw cannot_write(path_, err);
  }
}

AtomicFile::~AtomicFile() {
  if (!done_) discard();
}

void AtomicFile::commit() {
  if (done_) throw std::logic_error(path_ + ": AtomicFile committed twice");
  out_.flush();
  bool written = bool(out_);
  out_.close();
  if (!written || out_.fail()) {
    discard();
    throw InputError(path_ + ": write error (disk full?)");
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    int err = errno;
    discard();
    throw cannot_write(path_, err);
  }
  done_ = true;
}

void AtomicFile::discard() {
  if (out_.is_open()) out_.close();
  std::remove(temp_.c_str());
  done_ = true;
}

}  // namespace pmlab
