// Kind `cachesim`: the index sweep's balance or lookup kernel run by
// pmlab-cache-kernel under cachegrind with a chosen cache hierarchy (the
// parameters and figures are declared below and shown by `pmlab sweep
// --describe cachesim`). A point's kernel counts are those of a run with the
// kernel minus those of a run with --setup-only (experiments/cache_kernel.cpp
// says why). The kernel binary is pmlab-cache-kernel beside pmlab
// (PMLAB_CACHE_KERNEL overrides); valgrind is PMLAB_VALGRIND or the one on
// PATH; either missing fails the first build (exit 1) before anything is
// written.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <optional>

#include "base/error.h"
#include "base/points_csv.h"
#include "indexes/registry.h"
#include "study/cachegrind.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

namespace fs = std::filesystem;

// One grid point: every parameter is a build parameter (each point is its
// own two valgrind runs).
struct CachesimPoint : SweepCommon {
  std::string kernel = "balance";
  size_t points = 100000;
  size_t maps = 1;
  std::string index = "jensen";
  uint64_t seed = 1;
  size_t queries = 200;
  size_t k = 500;
  size_t llc = 1048576;
  size_t llc_ways = 16;
  size_t line = 64;
  size_t d1 = 49152;
  size_t d1_ways = 12;
};

const ParamTable<CachesimPoint>& cachesim_params() {
  using P = ParamTable<CachesimPoint>;
  constexpr ParamRole build = ParamRole::build;
  static const P table = {
      P::repetitions(),
      P::param("kernel", &CachesimPoint::kernel, build,
               "balance: build the M indexes; lookup: `queries` k-NN queries, query i in map "
               "i % M"),
      P::param("points", &CachesimPoint::points, build, "N, as in kind index"),
      P::param("maps", &CachesimPoint::maps, build, "M, as in kind index"),
      P::param("index", &CachesimPoint::index, build,
               "registry spec passed through to the kernel: any back end but embree (the "
               "kernel is built without Embree, whose AVX-512 valgrind cannot decode)"),
      P::param("seed", &CachesimPoint::seed, build, "of the points"),
      P::param("queries", &CachesimPoint::queries, build,
               "lookup's queries (cachegrind ran these kernels 7 to 12x slower than native "
               "here, plus 0.7 s to start)"),
      P::param("k", &CachesimPoint::k, build, "neighbours per query"),
      P::param("llc", &CachesimPoint::llc, build, "simulated last-level cache in bytes"),
      P::param("llc_ways", &CachesimPoint::llc_ways, build, "its associativity"),
      P::param("line", &CachesimPoint::line, build,
               "line bytes of every cache (the I1 cache is 32 KiB, 8 ways)"),
      P::param("d1", &CachesimPoint::d1, build,
               "simulated L1 data cache in bytes: fixed at this machine's 48 KiB rather than "
               "read from the environment, so that rows compare across machines (not l1d, an "
               "environment column)"),
      P::param("d1_ways", &CachesimPoint::d1_ways, build, "its associativity"),
      P::threads(),
  };
  return table;
}

struct CachesimTimings {
  std::vector<double> sim, sim_setup;
};

const TimingTable<CachesimTimings>& cachesim_timings() {
  static const TimingTable<CachesimTimings> table = {
      {"sim", &CachesimTimings::sim,
       "wall seconds of the valgrind run with the kernel (informational, one run)"},
      {"sim_setup", &CachesimTimings::sim_setup,
       "wall seconds of the --setup-only run (informational, one run)"},
  };
  return table;
}

struct CachesimFigures {
  std::optional<double> ir, dr, dw, d1_misses, ll_misses, kernel_ir, kernel_d1_misses,
      kernel_ll_misses, setup_ir, setup_ll_misses;
};

const FigureTable<CachesimFigures>& cachesim_figures() {
  using F = CachesimFigures;
  // The kernel's own counts: the run with the kernel minus the --setup-only run.
  static const char* const per =
      " per photon (balance: divided by points) or per query (lookup), the run with the kernel "
      "minus the --setup-only run";
  static const FigureTable<F> table = {
      {"ir", &F::ir, std::string("instructions") + per},
      {"dr", &F::dr, std::string("data reads") + per},
      {"dw", &F::dw, std::string("data writes") + per},
      {"d1_misses", &F::d1_misses, std::string("D1mr + D1mw") + per},
      {"ll_misses", &F::ll_misses, std::string("DLmr + DLmw, data misses in the last level") + per},
      {"kernel_ir", &F::kernel_ir, "instructions of the whole run with the kernel"},
      {"kernel_d1_misses", &F::kernel_d1_misses, "D1 misses of the whole run with the kernel"},
      {"kernel_ll_misses", &F::kernel_ll_misses,
       "last-level data misses of the whole run with the kernel"},
      {"setup_ir", &F::setup_ir, "instructions of the whole --setup-only run"},
      {"setup_ll_misses", &F::setup_ll_misses,
       "last-level data misses of the whole --setup-only run"},
  };
  return table;
}

using CachesimKind = SweepKindOf<CachesimPoint, CachesimTimings, CachesimFigures>;

constexpr const char* kKernelName = "pmlab-cache-kernel";
// The one back end the kernel is built without (experiments/cache_kernel.cpp):
// Embree dispatches AVX-512 at run time, which valgrind cannot decode.
constexpr const char* kNotInKernel = "embree";

CacheHierarchy hierarchy_of(const CachesimPoint& p) {
  CacheHierarchy h;
  h.i1 = {32768, 8, p.line};
  h.d1 = {p.d1, p.d1_ways, p.line};
  h.ll = {p.llc, p.llc_ways, p.line};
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

class CachesimBuild : public CachesimKind::Build {
 public:
  CachesimBuild(const CachesimPoint& p, const std::string& valgrind, const std::string& kernel) {
    std::vector<std::string> command = {kernel,
                                        "--kernel",
                                        p.kernel,
                                        "--index",
                                        p.index,
                                        "--points",
                                        std::to_string(p.points),
                                        "--maps",
                                        std::to_string(p.maps),
                                        "--queries",
                                        std::to_string(p.queries),
                                        "--k",
                                        std::to_string(p.k),
                                        "--seed",
                                        std::to_string(p.seed)};
    // Both runs spell the flag alike, so that parsing it costs the same.
    CachegrindRun with_kernel{valgrind, hierarchy_of(p), command};
    CachegrindRun setup = with_kernel;
    with_kernel.command.push_back("--setup-only=false");
    setup.command.push_back("--setup-only=true");
    // The two runs are independent: side by side when two threads are allowed.
    if (p.threads >= 2) {
      auto later = std::async(std::launch::async, [&] { return run_cachegrind(setup); });
      kernel_ = run_cachegrind(with_kernel);
      setup_ = later.get();
    } else {
      kernel_ = run_cachegrind(with_kernel);
      setup_ = run_cachegrind(setup);
    }
    per_ = p.kernel == "balance" ? double(p.points) : double(p.queries);
  }

  CachesimKind::Result run(const CachesimPoint&) override {
    const Counts k = counts_of(kernel_.counts), s = counts_of(setup_.counts);
    // Signed: a kernel run's count can in principle fall below the setup run's.
    auto per = [&](uint64_t a, uint64_t b) { return (double(a) - double(b)) / per_; };
    CachesimKind::Result m;
    m.timings.sim = {kernel_.seconds};
    m.timings.sim_setup = {setup_.seconds};
    CachesimFigures& f = m.figures;
    f.ir = per(k.ir, s.ir);
    f.dr = per(k.dr, s.dr);
    f.dw = per(k.dw, s.dw);
    f.d1_misses = per(k.d1, s.d1);
    f.ll_misses = per(k.ll, s.ll);
    f.kernel_ir = double(k.ir);
    f.kernel_d1_misses = double(k.d1);
    f.kernel_ll_misses = double(k.ll);
    f.setup_ir = double(s.ir);
    f.setup_ll_misses = double(s.ll);
    return m;
  }

 private:
  CachegrindResult kernel_, setup_;
  double per_ = 1;
};

class CachesimSweep : public CachesimKind {
 public:
  CachesimSweep() : CachesimKind(cachesim_params(), cachesim_timings(), cachesim_figures()) {}

  void check(const CachesimPoint& p) const override {
    check_common_params(p);
    const std::pair<const char*, size_t> positive[] = {
        {"points", p.points}, {"maps", p.maps}, {"queries", p.queries},
        {"k", p.k},           {"llc", p.llc},   {"llc_ways", p.llc_ways},
        {"line", p.line},     {"d1", p.d1},     {"d1_ways", p.d1_ways}};
    for (const auto& [name, v] : positive)
      if (v < 1) throw ParamError(name, " must be at least 1");
    if (p.points > kMaxPoints) throw ParamError("points", " must be at most 1e9");
    if (p.maps > p.points)
      throw ParamError("maps", " must not exceed points (" + std::to_string(p.points) + ")");
    if (p.kernel != "balance" && p.kernel != "lookup")
      throw ParamError("kernel", " must be balance or lookup");
    checked_(p.index, [&] { check_index(p); });
    const CacheHierarchy h = hierarchy_of(p);
    const std::string line = ", line = " + std::to_string(p.line);
    for_key("llc", [&] {
      check_cache_geometry(h.ll, "with llc_ways = " + std::to_string(p.llc_ways) + line);
    });
    for_key("d1", [&] {
      check_cache_geometry(h.d1, "with d1_ways = " + std::to_string(p.d1_ways) + line);
    });
    for_key("line", [&] { check_cache_geometry(h.i1, "the I1 cache (32768 bytes, 8 ways)"); });
  }

  // The spec parsed (an index made, not built) once per distinct spec.
  void check_index(const CachesimPoint& p) const {
    for_key("index", [&] {
      const std::string name = make_index(p.index)->name();  // UsageError listing back ends
      if (name == kNotInKernel)
        throw ParamError("index", std::string(": ") + kKernelName +
                                      " holds every back end but embree (built without it: "
                                      "valgrind cannot decode the AVX-512 it dispatches)");
    });
  }

  std::unique_ptr<CachesimKind::Build> make_build(const CachesimPoint& p) override {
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

  double estimate(const CachesimPoint& p) const override {
    const double n = double(p.points), maps = double(p.maps);
    const double depth = std::log2(std::max(2.0, n / maps));
    const double start = 2.5e6 + 55 * n, build = 43 * n * depth;
    const double query = double(p.queries) * (2000 + 21 * double(p.k) * depth);
    const bool balance = p.kernel == "balance";
    auto seconds = [](double instructions) { return 0.7 + 3.2e-9 * instructions; };
    const double with_kernel = seconds(start + build + (balance ? 0 : query));
    const double setup = seconds(start + (balance ? 0 : build));
    return p.threads >= 2 ? std::max(with_kernel, setup) : with_kernel + setup;
  }

 private:
  std::string valgrind_, kernel_;
  CheckOnce checked_;
};

}  // namespace

std::unique_ptr<SweepKind> make_cachesim_sweep() {
  return std::make_unique<CachesimSweep>();
}

}  // namespace pmlab
