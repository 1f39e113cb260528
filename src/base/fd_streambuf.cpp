#include "base/fd_streambuf.h"

#include <unistd.h>

#include <cerrno>

namespace pmlab {

FdStreambuf::FdStreambuf() : buffer_(size_t(1) << 16) {
  setp(buffer_.data(), buffer_.data() + buffer_.size());
}

bool FdStreambuf::flush() {
  const char* p = pbase();
  while (p < pptr() && error_ == 0) {
    const ssize_t n = ::write(fd_, p, size_t(pptr() - p));
    if (n > 0)
      p += n;
    else if (n < 0 && errno == EINTR)
      continue;
    else
      error_ = n < 0 ? errno : EIO;  // 0 bytes written: no progress, no reason given
  }
  setp(buffer_.data(), buffer_.data() + buffer_.size());
  return error_ == 0;
}

FdStreambuf::int_type FdStreambuf::overflow(int_type c) {
  if (!flush()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

}  // namespace pmlab
