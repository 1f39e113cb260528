// The ranks of a run: one process (SelfComm) or the ranks an MPI launcher
// started (the pmlab-mpi module, base/mpi_comm.cpp). Library code takes a
// Comm& and works the same at N = 1, so every distributed algorithm has a
// one-process form that the tests compare against.
//
// MPI is initialised only when a launcher started pmlab
// (launched_by_mpi): MPI_Init costs about 0.5 s, and linking libmpi into
// every pmlab costs about 2 ms per start, so the MPI implementation is a
// module next to the executable that init_world dlopens only then.
//
// Collectives are all_to_all and what is built on it, in every rank's call
// order (as MPI's): a rank that calls one alone waits for the others. Point
// to point (send, poll) is for the sweep's dispatch. Waits poll and sleep:
// Open MPI's blocking calls spin a core that, on this machine, a rank's
// worker thread needs. Reductions gather every rank's value and fold them in
// rank order, so a sum of doubles does not depend on message timing.
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace pmlab {

using Bytes = std::vector<unsigned char>;

struct Message {
  int source = 0;
  int tag = 0;
  Bytes data;
};

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // The processor's name (MPI_Get_processor_name; the host name at N = 1).
  virtual const std::string& host() const = 0;

  // to[r] goes to rank r (to.size() == size()); the result's [r] came from
  // rank r. Any sizes, beyond 2^31 bytes too.
  virtual std::vector<Bytes> all_to_all(std::vector<Bytes> to) = 0;

  // Point to point on a tag >= 0: send returns at once (the data is copied);
  // poll returns a message with that tag from any rank if one has arrived.
  virtual void send(int to, int tag, const Bytes& data) = 0;
  virtual std::optional<Message> poll(int tag) = 0;

  // Ends every rank of the run with exit status `code` (MPI_Abort).
  [[noreturn]] virtual void abort(int code) = 0;

  // Bytes this rank sent to and received from other ranks, collectives
  // and point to point.
  uint64_t bytes_sent() const { return sent_; }
  uint64_t bytes_received() const { return received_; }

  // Built on all_to_all.
  std::vector<Bytes> all_gather(const Bytes& mine);
  // The root's data on every rank.
  Bytes broadcast(Bytes data, int root);
  // Every rank's data on the root (in rank order); empty elsewhere.
  std::vector<Bytes> gather(Bytes mine, int root);
  // Waits for a message on `tag` (poll, sleeping between polls).
  Message wait(int tag);

 protected:
  uint64_t sent_ = 0, received_ = 0;
};

// One process: every collective returns what it was given.
class SelfComm final : public Comm {
 public:
  SelfComm();
  int rank() const override { return 0; }
  int size() const override { return 1; }
  const std::string& host() const override { return host_; }
  std::vector<Bytes> all_to_all(std::vector<Bytes> to) override;
  void send(int to, int tag, const Bytes& data) override;
  std::optional<Message> poll(int tag) override;
  [[noreturn]] void abort(int code) override;

 private:
  std::string host_;
  std::vector<Message> queue_;
};

// "pmlab: " on one process; "pmlab: rank R of N (host): " where several
// ranks print, so that every message says whose it is.
std::string message_prefix(const Comm& comm);

// Writes `line` to stderr in one write(2). A launcher forwards each rank's
// stderr in the chunks it reads and prints other ranks' lines and its own
// notices (MPI_Abort's) between them: a line written piecewise can arrive
// cut in two.
void print_whole(const std::string& line);
// print_whole(message_prefix + `text` + newline).
void print_message(const Comm& comm, const std::string& text);

// Trivially copyable values to and from bytes.
template <class T>
Bytes to_bytes(const std::vector<T>& values) {
  static_assert(std::is_trivially_copyable_v<T>);
  Bytes b(values.size() * sizeof(T));
  if (!b.empty()) std::memcpy(b.data(), values.data(), b.size());
  return b;
}
template <class T>
std::vector<T> from_bytes(const Bytes& bytes) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> v(bytes.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// Typed all_to_all: to[r] goes to rank r.
template <class T>
std::vector<std::vector<T>> all_to_all(Comm& comm, const std::vector<std::vector<T>>& to) {
  std::vector<Bytes> out(to.size());
  for (size_t r = 0; r < to.size(); ++r) out[r] = to_bytes(to[r]);
  std::vector<Bytes> in = comm.all_to_all(std::move(out));
  std::vector<std::vector<T>> result(in.size());
  for (size_t r = 0; r < in.size(); ++r) result[r] = from_bytes<T>(in[r]);
  return result;
}

// Every rank's value, in rank order.
template <class T>
std::vector<T> all_gather_value(Comm& comm, const T& mine) {
  std::vector<Bytes> in = comm.all_gather(to_bytes(std::vector<T>{mine}));
  std::vector<T> values;
  for (const Bytes& b : in) values.push_back(from_bytes<T>(b).at(0));
  return values;
}

// Element-wise sum over the ranks, folded in rank order.
template <class T>
std::vector<T> all_sum(Comm& comm, const std::vector<T>& mine) {
  std::vector<T> sum(mine.size(), T{});
  for (const Bytes& b : comm.all_gather(to_bytes(mine))) {
    const std::vector<T> v = from_bytes<T>(b);
    for (size_t i = 0; i < sum.size() && i < v.size(); ++i) sum[i] += v[i];
  }
  return sum;
}

// The launcher's variables that mark a process it started, with the one
// found (empty: none). `getenv` is injectable for tests.
using GetEnv = std::function<const char*(const char*)>;
std::string mpi_launcher_variable(const GetEnv& getenv);
inline bool launched_by_mpi(const GetEnv& getenv) {
  return !mpi_launcher_variable(getenv).empty();
}

// Called once, first thing in main: under a launcher, loads the pmlab-mpi
// module from the executable's directory and initialises MPI (an InputError
// when the module cannot be loaded); otherwise the world is a SelfComm.
void init_world(int* argc, char*** argv);
// MPI_Finalize (every rank must call it; nothing after it).
void finalize_world();
// The world init_world set up (a SelfComm before that).
Comm& world();

// The module's entry point (base/mpi_comm.cpp): MPI_Init_thread with
// MPI_THREAD_FUNNELED (only the main thread calls MPI), or nullptr with
// *error set.
using MpiWorldFactory = Comm* (*)(int* argc, char*** argv, std::string* error);
using MpiFinalize = void (*)();
constexpr const char* kMpiModule = "pmlab-mpi.so";

}  // namespace pmlab
