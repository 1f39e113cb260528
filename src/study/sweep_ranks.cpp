#include "study/sweep_ranks.h"

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <mutex>
#include <new>
#include <optional>
#include <set>
#include <thread>

#include "base/error.h"
#include "base/interrupt_cleanup.h"
#include "base/stopwatch.h"

namespace pmlab {

namespace {

// Point-to-point tags of the dispatch: work to a rank, results to rank 0.
constexpr int kWorkTag = 1801, kResultTag = 1802;

// Messages, as a type byte and fixed-size fields:
//   to a worker  'G' build, count, points... | 'S' (stop)
//   to rank 0    'R' point, CSV line | 'D' kind_s, builds (the group is done;
//                ready for more) | 'E' point, exit code, message
class Packer {
 public:
  explicit Packer(char type) { bytes_.push_back(static_cast<unsigned char>(type)); }
  template <class T>
  Packer& put(const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof v);
    return *this;
  }
  Packer& text(const std::string& s) {
    put<uint64_t>(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    return *this;
  }
  const Bytes& bytes() const { return bytes_; }

 private:
  Bytes bytes_;
};

class Unpacker {
 public:
  explicit Unpacker(const Bytes& b) : b_(b) {}
  char type() {
    need(1);
    return static_cast<char>(b_[at_++]);
  }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string text() {
    const auto n = size_t(get<uint64_t>());
    need(n);
    std::string s(reinterpret_cast<const char*>(b_.data() + at_), n);
    at_ += n;
    return s;
  }

 private:
  void need(size_t n) const {
    if (b_.size() - at_ < n) throw std::logic_error("sweep: a dispatch message cut short");
  }
  const Bytes& b_;
  size_t at_ = 0;
};

// What a point's exception says, and the exit status it asks for.
struct Failure {
  int code = 1;
  std::string message;
};

Failure failure_of(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const UsageError& u) {
    return {2, u.what()};
  } catch (const std::bad_alloc&) {
    return {1, "out of memory (an allocation failed)"};
  } catch (const std::exception& x) {
    return {1, x.what()};
  } catch (...) {
    return {1, "an unknown error"};
  }
}

// "point 12 (k=5 ...)".
std::string point_name(const Grid& grid, uint64_t point) {
  const uint64_t b = point / grid.per_build();
  return "point " + std::to_string(point) + " (" +
         grid.point(b, point - b * grid.per_build()).params.describe() + ")";
}

// SIGTERM during a sweep over ranks: a flag for rank 0's main thread.
std::atomic<int> g_terminated{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_terminate(int) {
  g_terminated.store(1);
}

// Rank 0's SIGTERM handler for as long as it dispatches; the previous one
// (base/interrupt_cleanup.h's, which removes temporaries) comes back after.
class TerminateFlag {
 public:
  TerminateFlag() {
    // interrupt_cleanup installs its handlers at its first registration, and
    // only over the default action: registered once now, it never meets ours.
    unregister_temporary(register_temporary(std::string()));
    g_terminated.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_terminate;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGTERM, &sa, &old_);
  }
  ~TerminateFlag() { ::sigaction(SIGTERM, &old_, nullptr); }
  TerminateFlag(const TerminateFlag&) = delete;
  TerminateFlag& operator=(const TerminateFlag&) = delete;
  bool raised() const { return g_terminated.load() != 0; }

 private:
  struct sigaction old_ {};
};

// An event of rank 0's measuring thread, as a worker's message would say it.
struct LocalEvent {
  char type = 'R';
  uint64_t point = 0;
  std::string text;  // the row, or the error
  int code = 0;
  double kind_s = 0;
  size_t builds = 0;
};

// Rank 0's second thread: measures the groups the main thread gives it.
class LocalRank {
 public:
  LocalRank(const SweepConfig& config, SweepKind& kind, const Environment& env, const Grid& grid,
            const std::vector<SweepGroup>& groups)
      : grid_(grid), groups_(groups), thread_([this, &config, &kind, &env] {
          SweepMeasurer measurer(config, kind, env);
          run(measurer);
        }) {}
  ~LocalRank() { stop(); }
  LocalRank(const LocalRank&) = delete;
  LocalRank& operator=(const LocalRank&) = delete;

  void give(size_t group) {
    std::lock_guard<std::mutex> lock(mutex_);
    work_ = group;
    work_ready_.notify_one();
  }
  // Waits up to `pause` for an event; returns those that arrived.
  std::deque<LocalEvent> take(std::chrono::microseconds pause) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (events_.empty()) event_ready_.wait_for(lock, pause);
    std::deque<LocalEvent> out;
    out.swap(events_);
    return out;
  }
  // Ends the thread after its current point (that point is not reported).
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      work_ready_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
  }

 private:
  void push(LocalEvent e) {
    std::lock_guard<std::mutex> lock(mutex_);
    events_.push_back(std::move(e));
    event_ready_.notify_one();
  }
  bool stopping() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stop_;
  }
  void run(SweepMeasurer& measurer) {
    for (;;) {
      size_t g = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        work_ready_.wait(lock, [&] { return stop_ || work_; });
        if (stop_) return;
        g = *work_;
        work_.reset();
      }
      const SweepGroup& group = groups_[g];
      const uint64_t base = group.build * grid_.per_build();
      uint64_t current = group.points.front();
      try {
        measurer.start_build(grid_.point(group.build, current - base).params);
        for (uint64_t point : group.points) {
          if (stopping()) return;
          current = point;
          std::string line = measurer.measure(grid_.point(group.build, point - base));
          push({'R', point, std::move(line), 0, 0, 0});
        }
        push({'D', 0, {}, 0, measurer.kind_s(), measurer.builds()});
      } catch (...) {
        const Failure f = failure_of(std::current_exception());
        push({'E', current, f.message, f.code, 0, 0});
        return;
      }
    }
  }

  const Grid& grid_;
  const std::vector<SweepGroup>& groups_;
  std::mutex mutex_;
  std::condition_variable work_ready_, event_ready_;
  std::optional<size_t> work_;
  bool stop_ = false;
  std::deque<LocalEvent> events_;
  std::thread thread_;  // last: starts once the rest exists
};

// A worker rank: measures the groups rank 0 sends until it says stop.
SweepSummary run_worker(const SweepConfig& config, SweepKind& kind, const Environment& env,
                        const Grid& grid, Comm& comm) {
  SweepSummary summary;
  SweepMeasurer measurer(config, kind, env);
  for (;;) {
    const Message m = comm.wait(kWorkTag);
    Unpacker in(m.data);
    if (in.type() == 'S') break;
    const uint64_t b = in.get<uint64_t>();
    std::vector<uint64_t> points(size_t(in.get<uint64_t>()));
    for (uint64_t& p : points) p = in.get<uint64_t>();
    if (points.empty()) continue;
    const uint64_t base = b * grid.per_build();
    uint64_t current = points.front();
    try {
      measurer.start_build(grid.point(b, current - base).params);
      for (uint64_t point : points) {
        current = point;
        const std::string line = measurer.measure(grid.point(b, point - base));
        comm.send(0, kResultTag, Packer('R').put(point).text(line).bytes());
        ++summary.run;
      }
    } catch (...) {
      const Failure f = failure_of(std::current_exception());
      comm.send(0, kResultTag,
                Packer('E').put(current).put(int32_t(f.code)).text(f.message).bytes());
      // Rank 0 ends the run: wait for that (no more work comes).
      for (;;) comm.wait(kWorkTag);
    }
    comm.send(0, kResultTag,
              Packer('D').put(measurer.kind_s()).put(uint64_t(measurer.builds())).bytes());
  }
  summary.builds = measurer.builds();
  summary.kind_s = measurer.kind_s();
  return summary;
}

// Rank 0: the lock, the CSV, the queue, and its own measuring thread.
class Dispatcher {
 public:
  Dispatcher(const SweepConfig& config, SweepKind& kind, const SweepOptions& options,
             const Environment& env, Comm& comm, const std::vector<std::string>& hosts)
      : config_(config),
        kind_(kind),
        options_(options),
        env_(env),
        comm_(comm),
        hosts_(hosts),
        grid_(config, options.threads_default) {}

  SweepSummary run() {
    Stopwatch total;
    check_grid_limit(config_, grid_, options_.force);
    validate_grid(config_, kind_, grid_);
    SweepOutput out(config_, kind_, options_);
    const SweepPlan plan = plan_sweep(config_, kind_, grid_, options_.shard, options_.shards,
                                      [&](const Params& p) { return out.done(p); });
    groups_ = &plan.groups;
    SweepSummary summary;
    summary.csv = out.csv();
    summary.points = plan.points;
    summary.in_shard = plan.in_shard;
    summary.skipped = plan.skipped;
    const int n = comm_.size();
    busy_.assign(size_t(n), std::nullopt);
    received_.assign(size_t(n), 0);
    for (int r = 0; r < n; ++r) summary.ranks.push_back({r, hosts_[size_t(r)], 0, 0, 0});

    TerminateFlag terminated;
    LocalRank local(config_, kind_, env_, grid_, plan.groups);
    auto give = [&](int r) {
      if (next_ >= plan.groups.size()) return;
      const size_t g = next_++;
      busy_[size_t(r)] = g;
      received_[size_t(r)] = 0;
      ++summary.ranks[size_t(r)].groups;
      if (r == 0) return local.give(g);
      Packer work('G');
      work.put(plan.groups[g].build).put(uint64_t(plan.groups[g].points.size()));
      for (uint64_t p : plan.groups[g].points) work.put(p);
      comm_.send(r, kWorkTag, work.bytes());
    };
    auto row = [&](int r, const std::string& line) {
      out.write(line);
      ++received_[size_t(r)];
      ++summary.run;
      ++summary.ranks[size_t(r)].points;
      if (options_.on_point) options_.on_point();
    };
    auto done = [&](int r, double kind_s) {
      summary.ranks[size_t(r)].kind_s = kind_s;
      busy_[size_t(r)].reset();
      give(r);
    };
    for (int r = 0; r < n; ++r) give(r);
    for (;;) {
      if (terminated.raised()) end_terminated(summary);
      bool any = false;
      // Rank 0's own events; a short sleep when there are none.
      for (LocalEvent& e : local.take(std::chrono::microseconds(any_ ? 0 : 2000))) {
        any = true;
        if (e.type == 'R') row(0, e.text);
        if (e.type == 'D') done(0, e.kind_s);
        if (e.type == 'E') {
          local.stop();  // it has returned
          fail_local(e, summary);
        }
      }
      while (std::optional<Message> m = comm_.poll(kResultTag)) {
        any = true;
        Unpacker in(m->data);
        const char type = in.type();
        if (type == 'R') {
          in.get<uint64_t>();
          row(m->source, in.text());
        } else if (type == 'D') {
          const double kind_s = in.get<double>();
          in.get<uint64_t>();
          done(m->source, kind_s);
        } else if (type == 'E') {
          const uint64_t point = in.get<uint64_t>();
          const int code = in.get<int32_t>();
          fail_remote(m->source, point, code, in.text(), summary);
        }
      }
      any_ = any;
      if (next_ >= plan.groups.size() &&
          std::none_of(busy_.begin(), busy_.end(), [](const auto& g) { return g.has_value(); }))
        break;
    }
    local.stop();
    for (int r = 1; r < n; ++r) comm_.send(r, kWorkTag, Packer('S').bytes());
    for (const SweepRankShare& s : summary.ranks) {
      summary.kind_s += s.kind_s;
      summary.builds += s.groups;
    }
    summary.total_s = total.seconds();
    return summary;
  }

 private:
  std::string rank_name(int r) const {
    return "rank " + std::to_string(r) + " (" + hosts_[size_t(r)] + ")";
  }
  // The points being measured and not yet written, on every rank but `except`.
  std::string in_flight(int except) const {
    std::string list;
    for (size_t r = 0; r < busy_.size(); ++r) {
      if (!busy_[r] || int(r) == except) continue;
      const SweepGroup& g = (*groups_)[*busy_[r]];
      if (received_[r] >= g.points.size()) continue;
      list += (list.empty() ? "" : ", ") + point_name(grid_, g.points[received_[r]]) + " on " +
              rank_name(int(r));
    }
    return list.empty() ? "none" : list;
  }
  std::string rest(const SweepSummary& s, int except) const {
    return "; in flight, not written: " + in_flight(except) + "; " + std::to_string(s.run) +
           " rows written this run stay in " + s.csv +
           ": --resume (any number of ranks) runs "
           "the rest";
  }

  // A worker's point failed: said by rank 0 for it, then every rank ends.
  [[noreturn]] void fail_remote(int r, uint64_t point, int code, const std::string& what,
                                const SweepSummary& s) {
    print_message(comm_, "sweep " + config_.name + ": " + point_name(grid_, point) + " failed on " +
                             rank_name(r) + ": " + what + rest(s, r));
    comm_.abort(code);
    std::_Exit(code);  // abort does not return (an override's [[noreturn]] is not seen)
  }
  // Rank 0's own point failed: thrown (main ends every rank after it).
  [[noreturn]] void fail_local(const LocalEvent& e, const SweepSummary& s) {
    const std::string what = "sweep " + config_.name + ": " + point_name(grid_, e.point) +
                             " failed on " + rank_name(0) + ": " + e.text + rest(s, 0);
    if (e.code == 2) throw UsageError(what);
    throw InputError(what);
  }
  // SIGTERM (the launcher ending the run, as when a rank died): the row
  // being measured here is dropped; every written row is whole.
  [[noreturn]] void end_terminated(const SweepSummary& s) {
    print_message(comm_, "sweep " + config_.name +
                             ": ended by SIGTERM (a rank died, or the job was cancelled)" +
                             rest(s, -1));
    std::_Exit(1);  // the measuring thread is mid-point: no unwinding under it
  }

  const SweepConfig& config_;
  SweepKind& kind_;
  const SweepOptions& options_;
  const Environment& env_;
  Comm& comm_;
  const std::vector<std::string>& hosts_;
  const Grid grid_;
  const std::vector<SweepGroup>* groups_ = nullptr;
  std::vector<std::optional<size_t>> busy_;  // per rank: its group
  std::vector<size_t> received_;             // per rank: rows of its group written
  size_t next_ = 0;                          // the next group to hand out
  bool any_ = false;                         // the last round had events
};

}  // namespace

SweepPlan plan_sweep(const SweepConfig& config, const SweepKind& kind, const Grid& grid,
                     size_t shard, size_t shards, const std::function<bool(const Params&)>& done) {
  SweepPlan plan;
  const bool may_repeat = grid_may_repeat(config);
  std::set<std::string> planned;  // the parameter texts, when the grid may repeat a point
  for (uint64_t b = 0; b < grid.builds(); ++b) {
    SweepGroup group;
    group.build = b;
    grid.for_each_in_build(b, [&](const GridPoint& p) {
      ++plan.points;
      if (p.index % shards != shard) return;
      ++plan.in_shard;
      if (done && done(p.params)) {
        ++plan.skipped;
        return;
      }
      if (may_repeat && !planned.insert(p.params.describe()).second) return;
      group.points.push_back(p.index);
      group.estimate_s += kind.estimate_seconds(p.params);
    });
    if (!group.points.empty()) plan.groups.push_back(std::move(group));
  }
  std::stable_sort(
      plan.groups.begin(), plan.groups.end(),
      [](const SweepGroup& a, const SweepGroup& b) { return a.estimate_s > b.estimate_s; });
  return plan;
}

DispatchForecast forecast_dispatch(const std::vector<SweepGroup>& groups, int ranks) {
  DispatchForecast f;
  f.seconds.assign(size_t(ranks), 0);
  f.groups.assign(size_t(ranks), 0);
  f.points.assign(size_t(ranks), 0);
  for (const SweepGroup& g : groups) {
    const size_t r =
        size_t(std::min_element(f.seconds.begin(), f.seconds.end()) - f.seconds.begin());
    f.rank_of.push_back(int(r));
    f.seconds[r] += g.estimate_s;
    ++f.groups[r];
    f.points[r] += g.points.size();
  }
  f.makespan_s = f.seconds.empty() ? 0 : *std::max_element(f.seconds.begin(), f.seconds.end());
  return f;
}

SweepSummary run_sweep_ranks(const SweepConfig& config, SweepKind& kind,
                             const SweepOptions& options, const Environment& env, Comm& comm) {
  // Every rank's host, for rank 0's messages and shares (a collective, so
  // first: before rank 0 can fail alone).
  std::vector<std::string> hosts;
  for (const Bytes& b : comm.all_gather(Bytes(comm.host().begin(), comm.host().end())))
    hosts.emplace_back(b.begin(), b.end());
  if (comm.rank() != 0) {
    const Grid grid(config, options.threads_default);
    return run_worker(config, kind, env, grid, comm);
  }
  return Dispatcher(config, kind, options, env, comm, hosts).run();
}

}  // namespace pmlab
