// pmlab-cache-kernel: one kernel of the cache study, small enough to run under
// valgrind's cachegrind (src/cachegrind.h, sweep kind `cachesim`).
//
// Linked from pmlab_base and pmlab_indexes_v3, an x86-64-v3 build of every
// back end but embree (CMakeLists.txt): no Embree, no AVX-512, which valgrind
// cannot decode. A back end that dispatches its SIMD level at run time is
// pinned below AVX-512 by its environment (PMLAB_SIMD=avx2).
//
//   pmlab-cache-kernel --kernel balance|lookup [--index SPEC] [--points N] [--maps M]
//                      [--queries Q] [--k K] [--seed S] [--setup-only]
//
// Setup: N points split into M maps as the `index` sweep does (map m holds
// N/M points, the first N%M one more, random_points with the same per-map
// seeds), and an empty index per map. For lookup, setup also builds the
// indexes and draws the Q query points (random_points(Q, 2), as the index
// sweep). The kernel: balance builds the M indexes (build_indexes); lookup
// answers Q k-NN queries, query i in map i % M (k capped at the map's size,
// no radius limit). TBB is limited to one thread so counts are deterministic.
//
// Cachegrind 3.19 cannot count a region of a program, so the kernel's counts
// are the difference of two runs with the same arguments: the run with the
// kernel minus the run with --setup-only (which does everything but the
// kernel). Both runs print one JSON line (what was done and a checksum of the
// results, so the work cannot be optimised away) and leave through _exit,
// freeing nothing, so that neither counts a teardown the other lacks. Give
// the runs the same arguments spelt alike (`--setup-only=false` and
// `--setup-only=true`, as the cachesim sweep does): parsing a bare extra flag
// costs about 1,800 instructions, the two spellings differ by under 20, and
// any change to the arguments moves the stack a little. What is left is a
// small fixed offset (tens of misses per pair of runs), negligible beside
// kernels of 1e5 points or 200 queries of k = 500. The fixed costs of a build
// (allocations, build_indexes' sort) are the kernel's: about 6,000
// instructions per call and map even for one point.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/points_csv.h"
#include "base/spec.h"
#include "indexes/build_indexes.h"
#include "indexes/index.h"
#include "indexes/registry.h"
#include "study/point_maps.h"

namespace pmlab {

namespace {

struct Args {
  std::string kernel, index = "jensen";
  size_t points = 100000, maps = 1, queries = 200, k = 500;
  uint64_t seed = 1;
  bool setup_only = false;
};

int run(const Args& a) {
  if (a.kernel != "balance" && a.kernel != "lookup")
    throw UsageError("--kernel: expected balance or lookup, got '" + a.kernel + "'");
  if (a.points < 1 || a.maps < 1 || a.maps > a.points)
    throw UsageError("--points and --maps: need 1 <= maps <= points");
  if (a.kernel == "lookup" && (a.queries < 1 || a.k < 1))
    throw UsageError("--queries and --k must be at least 1");
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  // TBB sets its scheduler up at the first parallel call (some 6,000
  // instructions): in the setup, not in the balance kernel.
  tbb::parallel_for(size_t(0), size_t(1), [](size_t) {});

  // Setup.
  std::vector<std::vector<Vec3f>> points;
  std::vector<std::unique_ptr<PointIndex>> indexes;
  std::vector<IndexBuild> builds;
  for (size_t m = 0; m < a.maps; ++m) {
    points.push_back(random_points(map_points(a.points, a.maps, m), map_seed(a.seed, m)));
    indexes.push_back(make_index(a.index));
  }
  for (size_t m = 0; m < a.maps; ++m)
    builds.push_back({indexes[m].get(), points[m].data(), points[m].size()});
  const bool lookup = a.kernel == "lookup";
  std::vector<Vec3f> queries;
  if (lookup) {
    build_indexes(builds);
    queries = random_points(a.queries, kQuerySeed);
  }

  // The kernel.
  uint64_t checksum = 0;
  QueryStats stats;
  if (!a.setup_only) {
    if (lookup) {
      std::vector<Neighbor> out;
      const float inf = std::numeric_limits<float>::infinity();
      double dist_sum = 0;
      for (size_t q = 0; q < queries.size(); ++q) {
        const size_t m = q % a.maps;
        indexes[m]->knn(queries[q], std::min(a.k, points[m].size()), inf, out, stats);
        for (const Neighbor& nb : out) {
          checksum += nb.id + 1;
          dist_sum += nb.dist2;
        }
      }
      uint64_t bits;
      std::memcpy(&bits, &dist_sum, sizeof bits);
      checksum ^= bits;
    } else {
      build_indexes(builds);
      for (const auto& index : indexes) checksum += index->memory_bytes();
    }
  }

  std::printf(
      "{\"kernel\": \"%s\", \"index\": \"%s\", \"points\": %zu, \"maps\": %zu, \"queries\": %zu, "
      "\"k\": %zu, \"seed\": %llu, \"setup_only\": %s, \"nodes\": %llu, \"distances\": %llu, "
      "\"checksum\": %llu}\n",
      a.kernel.c_str(), indexes.front()->spec().c_str(), a.points, a.maps, lookup ? a.queries : 0,
      lookup ? a.k : 0, (unsigned long long)a.seed, a.setup_only ? "true" : "false",
      (unsigned long long)stats.nodes_visited, (unsigned long long)stats.distances,
      (unsigned long long)checksum);
  std::fflush(stdout);
  _exit(0);  // no teardown (see the top comment)
}

}  // namespace
}  // namespace pmlab

int main(int argc, char** argv) {
  pmlab::Args a;
  CLI::App app{"One kernel of the cache study, for cachegrind (see experiments/cache_kernel.cpp)"};
  app.add_option("--kernel", a.kernel, "balance: build the M indexes; lookup: Q k-NN queries")
      ->required();
  app.add_option("--index", a.index,
                 "Back end spec: any back end but embree (jensen[:record=..], nanoflann[:leaf=..], ...)")
      ->capture_default_str();
  app.add_option("--points", a.points, "Points N over all maps")->capture_default_str();
  app.add_option("--maps", a.maps, "Maps M")->capture_default_str();
  app.add_option("--queries", a.queries, "Queries Q (lookup)")->capture_default_str();
  app.add_option("--k", a.k, "Neighbours per query (lookup)")->capture_default_str();
  app.add_option("--seed", a.seed, "Seed of the points")->capture_default_str();
  app.add_flag("--setup-only", a.setup_only, "Everything but the measured kernel");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return pmlab::run(a);
  } catch (const pmlab::UsageError& e) {
    std::cerr << "pmlab-cache-kernel: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pmlab-cache-kernel: " << e.what() << "\n";
    return 1;
  }
}
