// An exclusive advisory lock on a file (flock(2), LOCK_EX | LOCK_NB): one
// writer at a time for an output that is appended in place (the sweep's CSV).
// The lock file holds its holder's host and pid, for the message a second
// writer gets. The kernel drops a flock when its process dies, so a lock file
// left by a killed process is not a lock: the next one takes it.
//
//   FileLock lock(csv + ".lock");  // FileLockBusy when another process holds it
//   ...                            // released (and the file removed) at scope end
#pragma once

#include <string>

#include "base/error.h"

namespace pmlab {

// The lock is held by another process: host() and pid() as its file says
// (empty and 0 when it had not written them yet).
class FileLockBusy : public InputError {
 public:
  FileLockBusy(const std::string& path, std::string host, long pid);
  const std::string& host() const { return host_; }
  // "pid PID on host HOST", "" when the file did not say.
  std::string holder() const;
  long pid() const { return pid_; }

 private:
  std::string host_;
  long pid_ = 0;
};

class FileLock {
 public:
  // Creates `path` when absent (0644), locks it and writes "HOST PID\n"
  // into it. FileLockBusy when another process holds it; UsageError naming
  // `path` when something other than a regular file is there (a symbolic
  // link is not followed: its target is left alone); InputError naming
  // `path` when it cannot be created or locked. An error removes only a
  // file this call created.
  explicit FileLock(std::string path);
  // Removes the file, then releases the lock.
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// This machine's host name ("unknown" when gethostname fails).
std::string host_name();

}  // namespace pmlab
