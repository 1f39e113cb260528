#include "indexes/build_indexes.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <numeric>

namespace pmlab {

void build_indexes(const std::vector<IndexBuild>& builds) {
  std::vector<size_t> order(builds.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return builds[a].n > builds[b].n; });
  // One task per worker, each taking the next largest build from a shared
  // counter: longest-processing-time-first scheduling. (A parallel_for over
  // the sorted list would split it in halves, and the second worker would
  // start in the middle.)
  std::atomic<size_t> next{0};
  const int workers = std::min<int>(tbb::this_task_arena::max_concurrency(), int(builds.size()));
  tbb::parallel_for(
      0, workers,
      [&](int) {
        for (size_t i; (i = next.fetch_add(1)) < order.size();) {
          const IndexBuild& b = builds[order[i]];
          // Isolated: a back end that builds with TBB itself (Embree) must not
          // pick up the next outer build while it waits, out of order.
          tbb::this_task_arena::isolate([&] { b.index->build(b.points, b.n); });
        }
      },
      tbb::simple_partitioner());
}

}  // namespace pmlab
