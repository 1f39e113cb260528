// Output files that appear whole or not at all (docs/design.md, "Conventions":
// no partial output file), whatever is at the path (base/output_path.h has the
// policy). For a new path, a regular file or a symbolic link to one, writes go
// to a temporary file beside the (resolved) target, which commit() renames
// over it; without commit() (an exception, an early return) the temporary is
// removed and an existing target is left untouched. The temporary is also
// removed on SIGINT, SIGTERM and SIGHUP (base/interrupt_cleanup.h). A
// character device or a FIFO is written directly.
//
//   AtomicFile file(path);        // fails early if path cannot be written
//   file.stream() << ...;
//   file.commit();                // the target now holds everything written
#pragma once

#include <ostream>
#include <string>

#include "base/fd_streambuf.h"
#include "base/output_path.h"

namespace pmlab {

class AtomicFile {
 public:
  // Creates the temporary "<target>.tmp.<pid>.<n>" (or opens the device or
  // FIFO, which blocks until a FIFO has a reader). InputError naming `path`
  // when it cannot be written (its directory does not exist or is not
  // writable); UsageError for a kind of file pmlab does not write to (a
  // directory, a socket: resolve_output).
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  const std::string& path() const { return target_.path; }

  // Flushes, checks every write succeeded and renames the temporary over the
  // target. InputError naming `path` and the reason otherwise (the temporary
  // is removed). Crash durability (fsync) is not attempted: the point is no
  // partial file.
  void commit();

 private:
  void discard();

  OutputTarget target_;
  std::string temp_;  // empty when written directly
  int fd_ = -1;
  int slot_ = -1;  // in the interrupt registry
  FdStreambuf buf_;
  std::ostream out_;
  bool done_ = false;
};

// Fails as AtomicFile(path) would, without writing anything: a regular
// output's temporary is created and removed, a device or FIFO is only checked
// for write permission (opening a FIFO would hand its reader an empty file).
void check_writable(const std::string& path);

}  // namespace pmlab
