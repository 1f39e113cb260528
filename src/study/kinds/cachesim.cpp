// Kind `cachesim`: the index sweep's balance or lookup kernel run by
// pmlab-cache-kernel under cachegrind with a chosen cache hierarchy
// (sweep_config.h documents the parameters and figures). A point's kernel
// counts are those of a run with the kernel minus those of a run with
// --setup-only (experiments/cache_kernel.cpp says why).
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <optional>

#include "base/error.h"
#include "indexes/registry.h"
#include "study/cachegrind.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

namespace fs = std::filesystem;

using B = ParamRole;
using T = ParamType;

enum Timing { kSim, kSimSetup };
enum Figure {
  kIr,
  kDr,
  kDw,
  kD1Misses,
  kLlMisses,
  kKernelIr,
  kKernelD1Misses,
  kKernelLlMisses,
  kSetupIr,
  kSetupLlMisses,
  kFigureCount
};

constexpr const char* kKernelName = "pmlab-cache-kernel";
// The back ends the kernel is built with (experiments/cache_kernel.cpp).
const char* const kKernelBackends[] = {"brute", "jensen", "nanoflann"};

std::string at(const Params& p) {
  return " (point " + p.describe() + ")";
}

CacheHierarchy hierarchy_of(const Params& p) {
  const size_t line = size_t(p.integer("line"));
  CacheHierarchy h;
  h.i1 = {32768, 8, line};
  h.d1 = {size_t(p.integer("d1")), size_t(p.integer("d1_ways")), line};
  h.ll = {size_t(p.integer("llc")), size_t(p.integer("llc_ways")), line};
  return h;
}

// The kernel beside this executable, or PMLAB_CACHE_KERNEL.
std::string find_kernel() {
  if (const char* env = std::getenv("PMLAB_CACHE_KERNEL"); env && *env) {
    if (::access(env, X_OK) != 0)
      throw InputError(std::string("PMLAB_CACHE_KERNEL=") + env +
                       ": not an executable file (build the kernel with "
                       "`cmake --build build --target pmlab-cache-kernel`)");
    return env;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path kernel = ec ? fs::path(kKernelName) : self.parent_path() / kKernelName;
  if (ec || ::access(kernel.c_str(), X_OK) != 0)
    throw InputError(kernel.string() +
                     ": not found (PMLAB_CACHE_KERNEL names another): build it with "
                     "`cmake --build build --target pmlab-cache-kernel`");
  return kernel.string();
}

struct Counts {
  uint64_t ir = 0, dr = 0, dw = 0, d1 = 0, ll = 0;
};

Counts counts_of(const CachegrindCounts& c) {
  Counts k;
  k.ir = cachegrind_count(c, "Ir");
  k.dr = cachegrind_count(c, "Dr");
  k.dw = cachegrind_count(c, "Dw");
  k.d1 = cachegrind_count(c, "D1mr") + cachegrind_count(c, "D1mw");
  k.ll = cachegrind_count(c, "DLmr") + cachegrind_count(c, "DLmw");
  return k;
}

class CachesimBuild : public SweepBuild {
 public:
  CachesimBuild(const Params& p, const std::string& valgrind, const std::string& kernel) {
    std::vector<std::string> command = {kernel,
                                        "--kernel",
                                        p.str("kernel"),
                                        "--index",
                                        p.str("index"),
                                        "--points",
                                        p.get("points").text,
                                        "--maps",
                                        p.get("maps").text,
                                        "--queries",
                                        p.get("queries").text,
                                        "--k",
                                        p.get("k").text,
                                        "--seed",
                                        p.get("seed").text};
    // Both runs spell the flag alike, so that parsing it costs the same.
    CachegrindRun with_kernel{valgrind, hierarchy_of(p), command};
    CachegrindRun setup = with_kernel;
    with_kernel.command.push_back("--setup-only=false");
    setup.command.push_back("--setup-only=true");
    // The two runs are independent: side by side when two threads are allowed.
    if (p.integer("threads") >= 2) {
      auto later = std::async(std::launch::async, [&] { return run_cachegrind(setup); });
      kernel_ = run_cachegrind(with_kernel);
      setup_ = later.get();
    } else {
      kernel_ = run_cachegrind(with_kernel);
      setup_ = run_cachegrind(setup);
    }
    per_ =
        p.str("kernel") == "balance" ? double(p.integer("points")) : double(p.integer("queries"));
  }

  Measurement run(const Params&) override {
    const Counts k = counts_of(kernel_.counts), s = counts_of(setup_.counts);
    // Signed: a kernel run's count can in principle fall below the setup run's.
    auto per = [&](uint64_t a, uint64_t b) { return (double(a) - double(b)) / per_; };
    Measurement m;
    m.timings = {{kernel_.seconds}, {setup_.seconds}};
    m.figures.resize(kFigureCount);
    m.figures[kIr] = per(k.ir, s.ir);
    m.figures[kDr] = per(k.dr, s.dr);
    m.figures[kDw] = per(k.dw, s.dw);
    m.figures[kD1Misses] = per(k.d1, s.d1);
    m.figures[kLlMisses] = per(k.ll, s.ll);
    m.figures[kKernelIr] = double(k.ir);
    m.figures[kKernelD1Misses] = double(k.d1);
    m.figures[kKernelLlMisses] = double(k.ll);
    m.figures[kSetupIr] = double(s.ir);
    m.figures[kSetupLlMisses] = double(s.ll);
    return m;
  }

 private:
  CachegrindResult kernel_, setup_;
  double per_ = 1;
};

class CachesimSweep : public SweepKind {
 public:
  const std::vector<ParamDef>& params() const override { return cachesim_sweep_params(); }
  const std::vector<std::string>& timings() const override {
    static const std::vector<std::string> t = {"sim", "sim_setup"};
    return t;
  }
  const std::vector<std::string>& figures() const override {
    static const std::vector<std::string> f = {"ir",
                                               "dr",
                                               "dw",
                                               "d1_misses",
                                               "ll_misses",
                                               "kernel_ir",
                                               "kernel_d1_misses",
                                               "kernel_ll_misses",
                                               "setup_ir",
                                               "setup_ll_misses"};
    return f;
  }

  void validate(const Params& p) const override {
    for (const char* name : {"repetitions", "points", "maps", "threads", "queries", "k", "llc",
                             "llc_ways", "line", "d1", "d1_ways"})
      if (p.integer(name) < 1)
        throw UsageError(std::string(name) + " must be at least 1, got " + p.get(name).text +
                         at(p));
    if (p.integer("points") > 1000000000)
      throw UsageError("points must be at most 1e9, got " + p.get("points").text + at(p));
    if (p.integer("maps") > p.integer("points"))
      throw UsageError("maps (" + p.get("maps").text + ") must not exceed points (" +
                       p.get("points").text + ")" + at(p));
    if (p.integer("seed") < 0) throw UsageError("seed must be >= 0" + at(p));
    if (p.str("kernel") != "balance" && p.str("kernel") != "lookup")
      throw UsageError("kernel must be balance or lookup, got '" + p.str("kernel") + "'" + at(p));
    const std::string name = make_index(p.str("index"))->name();  // UsageError listing back ends
    bool in_kernel = false;
    for (const char* b : kKernelBackends) in_kernel = in_kernel || name == b;
    if (!in_kernel)
      throw UsageError("index '" + p.str("index") + "': " + kKernelName +
                       " holds brute, jensen and nanoflann only (no Embree or FLANN)" + at(p));
    const CacheHierarchy h = hierarchy_of(p);
    const std::string line = ", line=" + p.get("line").text;
    check_cache_geometry(
        h.ll, "llc=" + p.get("llc").text + ", llc_ways=" + p.get("llc_ways").text + line + at(p));
    check_cache_geometry(
        h.d1, "d1=" + p.get("d1").text + ", d1_ways=" + p.get("d1_ways").text + line + at(p));
    check_cache_geometry(h.i1, "I1 (32768 bytes, 8 ways" + line + ")" + at(p));
  }

  std::unique_ptr<SweepBuild> build(const Params& p) override {
    if (valgrind_.empty()) valgrind_ = find_valgrind();
    if (kernel_.empty()) kernel_ = find_kernel();
    return std::make_unique<CachesimBuild>(p, valgrind_, kernel_);
  }

  // A model fitted to one measurement (jensen:record=40, 1e5 and 1e6 points,
  // k = 500, on this 2-core machine under load): valgrind starts in 0.7 s and
  // then simulates about 3.2 ns per instruction; the kernel program executes
  // 2.5M instructions to start, 55 per point to draw them, 43 per point per
  // level of the trees' depth to build them and 2,000 + 21 per neighbour per
  // level for a query. The setup-only run does all but the kernel; with
  // threads >= 2 both runs overlap.
  // Counts are deterministic: no warm-up run (each point is simulated once).
  bool needs_warm_up() const override { return false; }

  double estimate_seconds(const Params& p) const override {
    const double n = double(p.integer("points")), maps = double(p.integer("maps"));
    const double depth = std::log2(std::max(2.0, n / maps));
    const double start = 2.5e6 + 55 * n, build = 43 * n * depth;
    const double query =
        double(p.integer("queries")) * (2000 + 21 * double(p.integer("k")) * depth);
    const bool balance = p.str("kernel") == "balance";
    auto seconds = [](double instructions) { return 0.7 + 3.2e-9 * instructions; };
    const double with_kernel = seconds(start + build + (balance ? 0 : query));
    const double setup = seconds(start + (balance ? 0 : build));
    return p.integer("threads") >= 2 ? std::max(with_kernel, setup) : with_kernel + setup;
  }

 private:
  std::string valgrind_, kernel_;
};

}  // namespace

const std::vector<ParamDef>& cachesim_sweep_params() {
  static const std::vector<ParamDef> defs = {
      {"repetitions", T::integer, B::build, "1"}, {"kernel", T::text, B::build, "balance"},
      {"points", T::integer, B::build, "100000"}, {"maps", T::integer, B::build, "1"},
      {"index", T::text, B::build, "jensen"},     {"seed", T::integer, B::build, "1"},
      {"queries", T::integer, B::build, "200"},   {"k", T::integer, B::build, "500"},
      {"llc", T::integer, B::build, "1048576"},   {"llc_ways", T::integer, B::build, "16"},
      {"line", T::integer, B::build, "64"},       {"d1", T::integer, B::build, "49152"},
      {"d1_ways", T::integer, B::build, "12"},    {"threads", T::integer, B::build, "0"},
  };
  return defs;
}

std::unique_ptr<SweepKind> make_cachesim_sweep() {
  return std::make_unique<CachesimSweep>();
}

}  // namespace pmlab
