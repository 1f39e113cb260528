// A progress bar with a rate and an ETA on stderr, drawn only when stderr is
// a terminal. add() is thread-safe and cheap: one atomic add, and a redraw at
// most every 100 ms by whichever thread wins the try-lock.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "base/stopwatch.h"

namespace pmlab {

class Progress {
 public:
  // `unit` names what is counted ("photons", "rows").
  Progress(std::string label, uint64_t total, std::string unit);
  ~Progress();  // finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void add(uint64_t n);
  // Draws the final state and ends the line; later calls do nothing.
  void finish();
  bool enabled() const { return enabled_; }

 private:
  void draw(uint64_t done, bool last);

  std::string label_, unit_;
  uint64_t total_;
  bool enabled_;
  std::atomic<uint64_t> done_{0};
  std::atomic<bool> finished_{false};
  std::mutex draw_mutex_;
  Stopwatch clock_;
  double last_draw_ = -1;
};

}  // namespace pmlab
