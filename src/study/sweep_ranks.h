// One sweep over the ranks of an MPI run (`mpirun -np N pmlab sweep CONFIG`):
// rank 0 holds the lock and the CSV as run_sweep does, and hands out build
// groups (the points of one build: built once, as in one process), largest
// estimated cost first, to ranks as they become free. Rank 0 measures too:
// its main thread does every Comm call (MPI_THREAD_FUNNELED) and writes the
// rows; a second thread measures groups from the same queue, so on two cores
// two ranks measure and neither waits for a rank that only dispatches.
//
// Workers send each finished row (its CSV line, with their host and rank)
// to rank 0, which writes it whole and flushed, in completion order: the CSV
// holds the one-process rows, in another order, with other times, hosts and
// ranks. --resume and --shard select points as in one process, whatever N.
//
// Failure: a point that throws on a rank is sent to rank 0, which prints it
// naming the point and the rank, with the points still in flight, and ends
// every rank (Comm::abort, exit 1; 2 for a usage error) with every row
// written whole. A rank that dies makes the launcher send SIGTERM to the
// others: rank 0 catches it during the run, drops the row it is measuring,
// prints the points in flight on each rank and exits 1; workers die of it.
// `--resume` (any N) completes the rest.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "base/comm.h"
#include "study/sweep.h"

namespace pmlab {

// The points of one build that a run measures, in point order.
struct SweepGroup {
  uint64_t build = 0;
  std::vector<uint64_t> points;  // point numbers
  double estimate_s = 0;         // the kind's model, summed over the points
};

struct SweepPlan {
  std::vector<SweepGroup> groups;  // in dispatch order
  size_t points = 0, in_shard = 0, skipped = 0;
};

// The groups of the points of this shard that `done` does not hold, largest
// estimate first (ties: in build order); a point whose parameters equal an
// earlier one's (grid_may_repeat) is planned once.
SweepPlan plan_sweep(const SweepConfig& config, const SweepKind& kind, const Grid& grid,
                     size_t shard, size_t shards, const std::function<bool(const Params&)>& done);

// The dispatch simulated with the cost model: each group, in order, to the
// rank that becomes free first (ties: the lowest rank), as rank 0 hands
// them out when every estimate is exact.
struct DispatchForecast {
  std::vector<int> rank_of;            // per group of the plan
  std::vector<double> seconds;         // per rank
  std::vector<size_t> groups, points;  // per rank
  double makespan_s = 0;               // the largest rank's seconds
};
DispatchForecast forecast_dispatch(const std::vector<SweepGroup>& groups, int ranks);

// run_sweep over every rank of comm (every rank calls it, with the same
// arguments); rank 0 returns the summary with the ranks' shares, the others
// what they measured. At comm.size() == 1 rank 0 measures everything on its
// second thread (the in-process form the tests compare with run_sweep).
// Errors before any work (validation, lock, header) are rank 0's, as
// run_sweep's.
SweepSummary run_sweep_ranks(const SweepConfig& config, SweepKind& kind,
                             const SweepOptions& options, const Environment& env, Comm& comm);

}  // namespace pmlab
