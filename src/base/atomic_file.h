// Output files that appear whole or not at all (docs/design.md, "Conventions": no
// partial output file). Writes go to a temporary file beside the target,
// which commit() renames over it; without commit() (an exception, an early
// return) the temporary is removed and an existing target is left untouched.
//
//   AtomicFile file(path);        // fails early if path cannot be written
//   file.stream() << ...;
//   file.commit();                // the target now holds everything written
#pragma once

#include <fstream>
#include <string>

namespace pmlab {

class AtomicFile {
 public:
  // Creates the temporary "<path>.tmp.<pid>.<n>". InputError naming `path`
  // when its directory does not exist or is not writable, or when `path` is
  // a directory.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  const std::string& path() const { return path_; }

  // Flushes, checks every write succeeded and renames the temporary over the
  // target. InputError naming `path` otherwise (the temporary is removed).
  // Crash durability (fsync) is not attempted: the point is no partial file.
  void commit();

 private:
  void discard();

  std::string path_, temp_;
  std::ofstream out_;
  bool done_ = false;
};

}  // namespace pmlab
