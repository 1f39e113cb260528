#include "base/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace pmlab {

namespace {

// "12.3k", "4.56M": rates and counts in three significant figures.
std::string human(double v) {
  const char* suffix[] = {"", "k", "M", "G"};
  int s = 0;
  while (v >= 1000 && s < 3) v /= 1000, ++s;
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 10 ? "%.2f%s" : v < 100 ? "%.1f%s" : "%.0f%s", v, suffix[s]);
  return buf;
}

}  // namespace

Progress::Progress(std::string label, uint64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
  finish();
}

void Progress::add(uint64_t n) {
  uint64_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
  if (!enabled_) return;
  std::unique_lock<std::mutex> lock(draw_mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  double now = clock_.seconds();
  if (now - last_draw_ < 0.1) return;
  last_draw_ = now;
  draw(done, false);
}

void Progress::finish() {
  if (finished_.exchange(true) || !enabled_) return;
  std::lock_guard<std::mutex> lock(draw_mutex_);
  draw(done_.load(), true);
}

void Progress::draw(uint64_t done, bool last) {
  constexpr int kWidth = 30;
  double t = clock_.seconds();
  double fraction = total_ ? std::min(1.0, double(done) / double(total_)) : 1.0;
  int filled = int(fraction * kWidth);
  double rate = t > 0 ? double(done) / t : 0;
  std::string bar(size_t(filled), '#');
  bar.resize(kWidth, '.');
  char eta[32] = "";
  if (!last && rate > 0 && done < total_)
    std::snprintf(eta, sizeof eta, " ETA %.0fs", double(total_ - done) / rate);
  std::fprintf(stderr, "\r%s [%s] %3.0f%% %s/s %s%s%s\033[K%s", label_.c_str(), bar.c_str(),
               100 * fraction, human(rate).c_str(), unit_.c_str(), eta,
               last ? (" in " + human(t) + "s").c_str() : "", last ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace pmlab
