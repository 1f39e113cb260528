// The pmlab-mpi module: Comm over MPI (Open MPI 4.1), loaded by init_world
// (base/comm.h) only when a launcher started pmlab. It links libmpi and
// nothing of pmlab but the header.
//
// all_to_all runs on its own duplicate of MPI_COMM_WORLD, so that the
// dispatch's point-to-point tags never meet a collective's messages: first
// every pair's sizes, then the data in pieces of at most 2^30 bytes (MPI
// counts are ints), every transfer non-blocking and tested with sleeps in
// between, so that a waiting rank leaves its core to the others.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <list>
#include <stdexcept>
#include <thread>

#include "base/comm.h"

namespace pmlab {

namespace {

constexpr size_t kPiece = size_t(1) << 30;
constexpr int kSizeTag = 1, kDataTag = 2;

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(rc, text, &length);
  throw std::runtime_error(std::string(what) + ": " + std::string(text, size_t(length)));
}

void wait_all(std::vector<MPI_Request>& requests) {
  if (requests.empty()) return;
  for (auto pause = std::chrono::microseconds(5);;
       pause = std::min(2 * pause, decltype(pause)(500))) {
    int done = 0;
    check(MPI_Testall(int(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE),
          "MPI_Testall");
    if (done) break;
    std::this_thread::sleep_for(pause);
  }
  requests.clear();
}

class MpiComm final : public Comm {
 public:
  MpiComm() {
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
    check(MPI_Comm_dup(MPI_COMM_WORLD, &collective_), "MPI_Comm_dup");
    char name[MPI_MAX_PROCESSOR_NAME];
    int length = 0;
    MPI_Get_processor_name(name, &length);
    host_.assign(name, size_t(length));
  }
  ~MpiComm() override {
    for (Pending& p : pending_) MPI_Wait(&p.request, MPI_STATUS_IGNORE);
    MPI_Comm_free(&collective_);
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  const std::string& host() const override { return host_; }

  std::vector<Bytes> all_to_all(std::vector<Bytes> to) override {
    if (to.size() != size_t(size_))
      throw std::logic_error("all_to_all: " + std::to_string(to.size()) + " buffers for " +
                             std::to_string(size_) + " ranks");
    std::vector<Bytes> in(to.size());
    in[size_t(rank_)] = std::move(to[size_t(rank_)]);
    std::vector<unsigned long long> out_sizes(to.size()), in_sizes(to.size());
    std::vector<MPI_Request> requests;
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      out_sizes[size_t(r)] = to[size_t(r)].size();
      requests.emplace_back();
      check(MPI_Irecv(&in_sizes[size_t(r)], 1, MPI_UNSIGNED_LONG_LONG, r, kSizeTag, collective_,
                      &requests.back()),
            "MPI_Irecv");
      requests.emplace_back();
      check(MPI_Isend(&out_sizes[size_t(r)], 1, MPI_UNSIGNED_LONG_LONG, r, kSizeTag, collective_,
                      &requests.back()),
            "MPI_Isend");
    }
    wait_all(requests);
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      Bytes& buffer = in[size_t(r)];
      buffer.resize(in_sizes[size_t(r)]);
      for (size_t at = 0; at < buffer.size(); at += kPiece) {
        requests.emplace_back();
        check(MPI_Irecv(buffer.data() + at, int(std::min(kPiece, buffer.size() - at)), MPI_BYTE, r,
                        kDataTag, collective_, &requests.back()),
              "MPI_Irecv");
      }
      const Bytes& data = to[size_t(r)];
      for (size_t at = 0; at < data.size(); at += kPiece) {
        requests.emplace_back();
        check(MPI_Isend(data.data() + at, int(std::min(kPiece, data.size() - at)), MPI_BYTE, r,
                        kDataTag, collective_, &requests.back()),
              "MPI_Isend");
      }
      sent_ += data.size() + sizeof(unsigned long long);
      received_ += buffer.size() + sizeof(unsigned long long);
    }
    wait_all(requests);
    return in;
  }

  void send(int to, int tag, const Bytes& data) override {
    if (data.size() > size_t(INT_MAX)) throw std::length_error("send: a message above 2 GB");
    reap();
    pending_.push_back({MPI_REQUEST_NULL, data});
    Pending& p = pending_.back();
    check(
        MPI_Isend(p.data.data(), int(p.data.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD, &p.request),
        "MPI_Isend");
    sent_ += data.size();
  }

  std::optional<Message> poll(int tag) override {
    reap();
    int flag = 0;
    MPI_Status status;
    check(MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
    if (!flag) return std::nullopt;
    int count = 0;
    check(MPI_Get_count(&status, MPI_BYTE, &count), "MPI_Get_count");
    Message m{status.MPI_SOURCE, tag, Bytes(size_t(count))};
    check(MPI_Recv(m.data.data(), count, MPI_BYTE, status.MPI_SOURCE, tag, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          "MPI_Recv");
    received_ += m.data.size();
    return m;
  }

  void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);  // MPI_Abort does not return; this says so to the compiler
  }

 private:
  struct Pending {
    MPI_Request request;
    Bytes data;
  };
  // Drops the sends that completed.
  void reap() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
      it = done ? pending_.erase(it) : std::next(it);
    }
  }

  int rank_ = 0, size_ = 1;
  MPI_Comm collective_ = MPI_COMM_NULL;
  std::string host_;
  std::list<Pending> pending_;  // a list: a request's buffer must not move
};

}  // namespace

}  // namespace pmlab

extern "C" pmlab::Comm* pmlab_mpi_world(int* argc, char*** argv, std::string* error) {
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    *error = "MPI_Init_thread failed";
    return nullptr;
  }
  try {
    return new pmlab::MpiComm();
  } catch (const std::exception& e) {
    *error = e.what();
    return nullptr;
  }
}

extern "C" void pmlab_mpi_finalize() {
  MPI_Finalize();
}
