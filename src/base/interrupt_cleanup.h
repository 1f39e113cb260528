// Temporary files removed when the process is interrupted: AtomicFile
// registers each temporary for as long as it exists, and SIGINT, SIGTERM or
// SIGHUP remove every registered one (unlink) before the process dies of the
// signal with its default action, so the exit status still says "killed by
// SIGINT". SIGKILL cannot be caught: a temporary "<out>.tmp.<pid>.<n>" is left
// then (the pid in its name tells whose it was).
//
// Thread safety: the handler may run on any thread at any time, so it takes no
// lock and allocates nothing: the registry is a fixed array of slots, each a
// preallocated path buffer guarded by a lock-free atomic state. A signal whose
// disposition is not the default when the first temporary is registered
// (ignored, as under nohup, or someone else's handler) is left alone.
#pragma once

#include <string>

namespace pmlab {

// Registers `path` for removal on an interrupt; the slot to unregister, or
// -1 when the registry is full or the path too long (the file is then simply
// not removed on an interrupt). Installs the handlers on first use.
int register_temporary(const std::string& path);

// Forgets the slot (-1: nothing). Call after the file was renamed or removed.
void unregister_temporary(int slot);

}  // namespace pmlab
