// N ranks in one process, one thread each: a Comm for in-process tests of
// distributed algorithms at N > 1 (SelfComm covers N = 1; tests/mpirun the
// real thing). run_ranks(n, f) calls f(comm) on n threads and returns each
// rank's result in rank order; an exception on any rank is rethrown (the
// others must throw alike, as the algorithms' collective decisions make them).
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "base/comm.h"

namespace pmlab::test {

class ThreadWorld {
 public:
  explicit ThreadWorld(int n) : n_(n), box_(size_t(n)), queues_(size_t(n)) {}
  int size() const { return n_; }

  // Every rank's `to` in, every rank's [rank] out.
  std::vector<Bytes> exchange(int rank, std::vector<Bytes> to) {
    if (to.size() != size_t(n_)) throw std::logic_error("all_to_all: wrong buffer count");
    box_[size_t(rank)] = std::move(to);
    arrive();
    std::vector<Bytes> in(static_cast<size_t>(n_));
    for (int r = 0; r < n_; ++r) in[size_t(r)] = box_[size_t(r)][size_t(rank)];
    arrive();  // nobody refills the box before every rank has read it
    return in;
  }
  void post(int from, int to, int tag, const Bytes& data) {
    std::lock_guard<std::mutex> lock(mutex_);
    queues_.at(size_t(to)).push_back({from, tag, data});
  }
  std::optional<Message> take(int rank, int tag) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& q = queues_[size_t(rank)];
    for (auto it = q.begin(); it != q.end(); ++it)
      if (it->tag == tag) {
        Message m = std::move(*it);
        q.erase(it);
        return m;
      }
    return std::nullopt;
  }

 private:
  void arrive() {
    std::unique_lock<std::mutex> lock(mutex_);
    const uint64_t generation = generation_;
    if (++arrived_ == n_) {
      arrived_ = 0;
      ++generation_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return generation_ != generation; });
    }
  }

  int n_;
  std::vector<std::vector<Bytes>> box_;
  std::vector<std::deque<Message>> queues_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int arrived_ = 0;
  uint64_t generation_ = 0;
};

class ThreadComm final : public Comm {
 public:
  ThreadComm(ThreadWorld& world, int rank) : world_(world), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return world_.size(); }
  const std::string& host() const override { return host_; }
  std::vector<Bytes> all_to_all(std::vector<Bytes> to) override {
    for (size_t r = 0; r < to.size(); ++r)
      if (int(r) != rank_) sent_ += to[r].size();
    std::vector<Bytes> in = world_.exchange(rank_, std::move(to));
    for (size_t r = 0; r < in.size(); ++r)
      if (int(r) != rank_) received_ += in[r].size();
    return in;
  }
  void send(int to, int tag, const Bytes& data) override {
    if (to != rank_) sent_ += data.size();
    world_.post(rank_, to, tag, data);
  }
  std::optional<Message> poll(int tag) override {
    std::optional<Message> m = world_.take(rank_, tag);
    if (m && m->source != rank_) received_ += m->data.size();
    return m;
  }
  [[noreturn]] void abort(int) override { std::terminate(); }

 private:
  ThreadWorld& world_;
  int rank_;
  std::string host_ = "thread";
};

template <class F>
auto run_ranks(int n, F f) {
  using R = decltype(f(std::declval<Comm&>()));
  ThreadWorld world(n);
  std::vector<R> results(static_cast<size_t>(n));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(n));
  std::vector<std::thread> threads;
  for (int r = 0; r < n; ++r)
    threads.emplace_back([&, r] {
      ThreadComm comm(world, r);
      try {
        results[size_t(r)] = f(comm);
      } catch (...) {
        errors[size_t(r)] = std::current_exception();
      }
    });
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace pmlab::test
