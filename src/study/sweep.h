// The sweep engine: experiment kinds behind one interface, and the runner
// that expands a config's grid, builds once per build point, measures every
// query point of it and appends one CSV row per point (sweep_config.h
// documents the config, the kinds and the columns).
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "study/environment.h"
#include "study/sweep_config.h"

namespace pmlab {

// What one grid point measured: seconds per repetition for each of the
// kind's timings (empty: does not apply), and each error figure.
struct Measurement {
  std::vector<std::vector<double>> timings;
  std::vector<std::optional<double>> figures;
};

// The state one build point shares with its query points.
class SweepBuild {
 public:
  virtual ~SweepBuild() = default;
  // Measures one query point (params: the full set, build parameters equal
  // to those this build was made with).
  virtual Measurement run(const Params& point) = 0;
};

class SweepKind {
 public:
  virtual ~SweepKind() = default;
  virtual const std::vector<ParamDef>& params() const = 0;
  virtual const std::vector<std::string>& timings() const = 0;
  virtual const std::vector<std::string>& figures() const = 0;
  // UsageError naming the parameter when a point's values are out of range
  // (run_sweep checks every point before any work).
  virtual void validate(const Params& point) const = 0;
  // Does the build-time work (timed `repetitions` times where it is a timing).
  virtual std::unique_ptr<SweepBuild> build(const Params& build) = 0;
  // A rough model of one point's seconds, for --dry-run and the warning.
  virtual double estimate_seconds(const Params& point) const = 0;
  // Whether the runner measures the first point once, untimed, before it
  // counts (run_sweep): false for a kind whose figures are not timings.
  virtual bool needs_warm_up() const { return true; }
};

// "index", "scene", "cachesim".
const std::vector<std::string>& sweep_kinds();
// UsageError listing the kinds for an unknown name.
std::unique_ptr<SweepKind> make_sweep_kind(const std::string& kind);
// The parameters of a kind (the same as make_sweep_kind(kind)->params()).
const std::vector<ParamDef>& sweep_kind_params(const std::string& kind);

std::unique_ptr<SweepKind> make_index_sweep();
std::unique_ptr<SweepKind> make_scene_sweep();
std::unique_ptr<SweepKind> make_cachesim_sweep();
const std::vector<ParamDef>& index_sweep_params();
const std::vector<ParamDef>& scene_sweep_params();
const std::vector<ParamDef>& cachesim_sweep_params();

// The median, min and max of a timing (nullopt when empty).
struct TimingSummary {
  double median = 0, min = 0, max = 0;
};
std::optional<TimingSummary> summarize(std::vector<double> seconds);

// The CSV header of a kind (sweep_config.h, "Outputs").
std::vector<std::string> sweep_columns(const SweepKind& kind);

struct SweepOptions {
  std::string out_dir;  // holds <name>.csv and <name>.json
  bool resume = false;
  size_t shard = 0, shards = 1;
  int threads_default = 0;  // for `threads`; 0: all cores
  // Called after each point is written (the CLI's progress bar).
  std::function<void()> on_point;
};

struct SweepSummary {
  size_t points = 0;  // in the grid
  size_t in_shard = 0;
  size_t run = 0;      // measured and written now
  size_t skipped = 0;  // already in the CSV (--resume)
  size_t builds = 0;   // SweepKind::build calls
  double total_s = 0;  // wall time of run_sweep
  double kind_s = 0;   // inside SweepKind::build and SweepBuild::run
  std::string csv;
};

// Runs the points of this shard that the CSV does not hold yet. InputError
// when the output cannot be written; UsageError when the CSV exists with
// rows and resume is off, or when its header differs from this kind's.
SweepSummary run_sweep(const SweepConfig& config, SweepKind& kind, const SweepOptions& options,
                       const Environment& env);

// "i/n", 0 <= i < n: UsageError naming --shard otherwise.
void parse_shard(const std::string& text, size_t& shard, size_t& shards);

}  // namespace pmlab
