#include "base/comm.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "base/error.h"

namespace pmlab {

std::vector<Bytes> Comm::all_gather(const Bytes& mine) {
  return all_to_all(std::vector<Bytes>(size_t(size()), mine));
}

Bytes Comm::broadcast(Bytes data, int root) {
  std::vector<Bytes> to(static_cast<size_t>(size()));
  if (rank() == root)
    for (int r = 0; r < size(); ++r)
      if (r != root) to[size_t(r)] = data;
  std::vector<Bytes> in = all_to_all(std::move(to));
  return rank() == root ? data : std::move(in[size_t(root)]);
}

std::vector<Bytes> Comm::gather(Bytes mine, int root) {
  std::vector<Bytes> to(static_cast<size_t>(size()));
  to[size_t(root)] = std::move(mine);
  std::vector<Bytes> in = all_to_all(std::move(to));
  if (rank() != root) in.clear();
  return in;
}

std::string message_prefix(const Comm& comm) {
  if (comm.size() == 1) return "pmlab: ";
  return "pmlab: rank " + std::to_string(comm.rank()) + " of " + std::to_string(comm.size()) +
         " (" + comm.host() + "): ";
}

void print_message(const Comm& comm, const std::string& text) {
  print_whole(message_prefix(comm) + text + "\n");
}

void print_whole(const std::string& line) {
  std::cerr.flush();  // what was printed before stays before
  for (size_t done = 0; done < line.size();) {
    const ssize_t n = ::write(STDERR_FILENO, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // stderr is gone: nobody to tell
    done += size_t(n);
  }
}

Message Comm::wait(int tag) {
  for (auto pause = std::chrono::microseconds(20);;
       pause = std::min(2 * pause, decltype(pause)(1000))) {
    if (std::optional<Message> m = poll(tag)) return std::move(*m);
    std::this_thread::sleep_for(pause);
  }
}

namespace {

std::string host_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

}  // namespace

SelfComm::SelfComm() : host_(host_name()) {}

std::vector<Bytes> SelfComm::all_to_all(std::vector<Bytes> to) {
  if (to.size() != 1)
    throw std::logic_error("all_to_all: one rank, " + std::to_string(to.size()) + " buffers");
  return to;
}

void SelfComm::send(int to, int tag, const Bytes& data) {
  if (to != 0) throw std::logic_error("send: no rank " + std::to_string(to) + " in one process");
  queue_.push_back({0, tag, data});
}

std::optional<Message> SelfComm::poll(int tag) {
  for (auto it = queue_.begin(); it != queue_.end(); ++it)
    if (it->tag == tag) {
      Message m = std::move(*it);
      queue_.erase(it);
      return m;
    }
  return std::nullopt;
}

void SelfComm::abort(int code) {
  std::exit(code);
}

std::string mpi_launcher_variable(const GetEnv& getenv) {
  // Open MPI's mpirun, a PMIx launcher (srun --mpi=pmix, prterun), SLURM's srun.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "SLURM_PROCID"})
    if (const char* value = getenv(v); value && *value) return v;
  return {};
}

namespace {

std::unique_ptr<Comm>& world_ptr() {
  static std::unique_ptr<Comm> w = std::make_unique<SelfComm>();
  return w;
}
MpiFinalize mpi_finalize = nullptr;

}  // namespace

void init_world(int* argc, char*** argv) {
  const std::string variable = mpi_launcher_variable(::getenv);
  if (variable.empty()) return;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string module = (exe.parent_path() / kMpiModule).string();
  const std::string why = "started by an MPI launcher (" + variable + " is set), ";
  void* handle = dlopen(module.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw InputError(why + "but " + module + " cannot be loaded: " + dlerror());
  auto factory = reinterpret_cast<MpiWorldFactory>(dlsym(handle, "pmlab_mpi_world"));
  auto finalize = reinterpret_cast<MpiFinalize>(dlsym(handle, "pmlab_mpi_finalize"));
  if (!factory || !finalize) throw InputError(why + "but " + module + " is not pmlab's MPI module");
  std::string error;
  Comm* comm = factory(argc, argv, &error);
  if (!comm) throw InputError(why + "but MPI did not start: " + error);
  world_ptr().reset(comm);
  mpi_finalize = finalize;
}

void finalize_world() {
  if (!mpi_finalize) return;
  world_ptr() = std::make_unique<SelfComm>();  // the MPI world's requests end first
  mpi_finalize();
  mpi_finalize = nullptr;
}

Comm& world() {
  return *world_ptr();
}

}  // namespace pmlab
