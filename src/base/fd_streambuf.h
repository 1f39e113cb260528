// An output stream buffer over a file descriptor that remembers why a write
// failed: std::filebuf says only that it failed, and a message should say
// "No space left on device". The descriptor is the caller's to close.
#pragma once

#include <streambuf>
#include <vector>

namespace pmlab {

class FdStreambuf : public std::streambuf {
 public:
  FdStreambuf();
  void attach(int fd) { fd_ = fd; }

  // Writes what is buffered; false on failure (error() says why).
  bool flush();
  // The errno of the first failed write, 0 when none failed.
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override;
  int sync() override { return flush() ? 0 : -1; }

 private:
  int fd_ = -1;
  int error_ = 0;
  std::vector<char> buffer_;
};

}  // namespace pmlab
