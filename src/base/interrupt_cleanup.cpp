#include "base/interrupt_cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstring>
#include <mutex>

namespace pmlab {

namespace {

// Slot states. Only the handler moves live -> removing, and only a thread
// that claimed a free slot writes its path, so the handler never reads a
// path being written, and a slot it is reading is never reused (the process
// dies right after).
enum : int { kFree = 0, kWriting = 1, kLive = 2, kRemoving = 3 };

constexpr int kSlots = 64;  // temporaries alive at once; more are not protected

struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
static_assert(std::atomic<int>::is_always_lock_free, "the handler needs lock-free atomics");

Slot g_slots[kSlots];

const int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void remove_temporaries(int sig) {
  for (Slot& s : g_slots) {
    int live = kLive;
    if (s.state.compare_exchange_strong(live, kRemoving)) ::unlink(s.path);
  }
  // SA_RESETHAND restored the default action and SA_NODEFER left the signal
  // unblocked: raising it again ends the process as the signal would have.
  ::raise(sig);
}

void install_handlers() {
  for (int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = remove_temporaries;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_NODEFER;
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace

int register_temporary(const std::string& path) {
  static std::once_flag installed;
  std::call_once(installed, install_handlers);
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int free = kFree;
    if (!g_slots[i].state.compare_exchange_strong(free, kWriting)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(kLive);
    return i;
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  int live = kLive;
  // Fails only when the handler is removing it: the process is ending then.
  g_slots[slot].state.compare_exchange_strong(live, kFree);
}

}  // namespace pmlab
