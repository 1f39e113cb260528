// Sweep configs: a TOML file naming an experiment kind, its fixed parameters
// and a grid of varied ones, expanded into the points `pmlab sweep` runs.
// Each kind declares its parameters once, in its file (src/study/kinds/):
// `pmlab sweep --describe [KIND] [--json]` lists them (type, role, default,
// doc) with the kind's timings and figures.
//
// clang-format off
// ## Sweep configs (pmlab sweep CONFIG.toml)
//
//   name = "fig7"             # required: names the outputs (letters, digits, - _ .)
//   kind = "index"            # required: a registered kind (pmlab sweep --describe)
//   repetitions = 5           # optional, default 3: every timing is measured this often
//   description = "..."       # optional
//   group = "paper"           # optional, ignored: experiments/run's group (results/<group>/)
//   [fixed]                   # parameters that do not vary: key = value
//   points = "random:1000000"
//   [build]                   # build axes: key = [values] (or one value); one build per combination
//   index = ["jensen", "nanoflann:leaf=10"]
//   maps = [1, 10, 100, 1000]
//   [query]                   # query axes: every build answers every combination of these
//   k = [50, 500]
//   [quick]                   # optional: what --quick changes (smaller sizes)
//   repetitions = 2
//   [quick.build]             # also [quick.fixed], [quick.query]
//   maps = [1, 10]
//
// --quick applies [quick]: a key of [quick.X] leaves the other tables of
// fixed, build and query and is set in [X] (in place when [X] has it, else
// after [X]'s keys: [quick] comes after [fixed], [build] and [query]); a
// top-level key of [quick] (only repetitions) replaces the top-level one and
// leaves the three tables. [quick] is checked with or without --quick, as the
// config it makes; the JSON copy is of the config run, without [quick].
//
// Every key must be a parameter of the kind; a key appears in one table only;
// a query parameter may be in [fixed] or [query] but not in [build], a build
// parameter in [fixed] or [build] but not in [query]; arrays are non-empty;
// values have the parameter's type (an integer is a number too; an integer
// parameter also takes "random:N"; a parameter without a default takes
// "none"). Unset parameters take their defaults. `repetitions` is also a
// build parameter, so it can be an axis. `threads` defaults to pmlab sweep's
// --threads (all cores when 0); the CSV shows the count used, so a --resume
// with another --threads (or on a machine with another core count) reruns
// the points that lack it. A point's bad value is refused before any work,
// naming its key, file and line: "fig7.toml:14: k = 0: must be at least 1
// (point ...)".
//
// Grid order: build points outer, query points inner; within each table the
// axes in file order, the last axis varying fastest. Points are numbered
// from 0 in this order; --shard i/n runs the points whose number % n == i.
// An axis holds each value once (two equal points would be two rows of one).
// The grid is counted first and enumerated, never held: one of more than
// 10^6 points is refused, with its count, unless --force (exit 2; one beyond
// 2^64 - 1 points always). Every point is checked before --dry-run prints
// or a run measures the first point: its values' ranges, its built-in scene
// and index specs parsed, the files it names (scene, reference) readable (a
// file's content is read at its first build).
// The first point a run measures is measured once more before that, the
// result dropped: a warm-up (a process's first 10-20 ms of work can run up to
// 3x slower: experiments/RESULTS.md); not for `cachesim`, whose counts are
// deterministic for the same binary and environment.
//
// ## Outputs (DIR = --out, default results/sweeps/<name>/)
//
// DIR/<name>.json: the config as JSON, written (whole) with the first row; neither file exists
// until a point has been measured.
// DIR/<name>.csv.lock: held (flock) by the one sweep writing the CSV, for its whole run, with
// its host and pid; a second sweep on the same CSV (or --resume) exits 1 naming them. Removed
// at the end; one left by a killed sweep is no lock (the kernel dropped it).
// DIR/<name>.csv: one row per point, each written whole and flushed. Columns, fixed per kind:
// the kind's parameters in its table's order (--describe), then <timing>_median_s,
// <timing>_min_s, <timing>_max_s for each timing, then the figures, then the environment: cpu,
// l1d, l2, l3 (bytes, 0 unknown), cache_source, caches (every level:
// name:size/line/ways/source, unknown line or ways left out, e.g.
// L1d:48K/64B/12w/cpuid;L2:1M/64B/8w/cpuid;L3:unknown), compiler, flags, libraries, git, date
// (UTC ISO 8601), host and rank (who measured it: rank 0 in one process). An empty cell is a figure that does not apply (null).
// clang-format on
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "study/sweep_params.h"

namespace pmlab {

struct Axis {
  std::string name;
  std::vector<ParamValue> values;  // one for [fixed]
  long line = 0;
};

struct SweepConfig {
  std::string path;  // for messages
  std::string name, kind, description;
  std::optional<long long> repetitions;   // the top-level key; unset: the parameter's default
  std::vector<Axis> fixed, build, query;  // in file order
  std::string json;                       // the whole config as JSON
};

// Parses and checks a config against its kind's parameters (sweep.h).
// UsageError "file:line: key: what" for bad content (a parse error, an
// unknown kind listing the kinds, an unknown key listing the kind's
// parameters, a wrong type, an empty array, a key in two tables, a build
// parameter in [query] or the reverse, a bad [quick]); InputError when the
// file cannot be read. quick: apply [quick] (--quick).
SweepConfig load_sweep_config(const std::string& path, bool quick = false);
SweepConfig parse_sweep_config(const std::string& text, const std::string& path,
                               bool quick = false);

// One grid point: its number in grid order and every parameter.
struct GridPoint {
  size_t index = 0;
  Params params;
};
// The points that share one build (the same build parameters).
struct BuildGroup {
  Params build;  // the full set, query parameters at their first values
  std::vector<GridPoint> points;
};

// The number of grid points; nullopt when it does not fit in 64 bits.
std::optional<uint64_t> grid_count(const SweepConfig& config);
// grid_count, or UsageError "FILE: the grid has more than 2^64 - 1 points".
size_t grid_size(const SweepConfig& config);

// The grid, enumerated lazily in the documented order (the same points and
// numbers as expand_grid): build combination b (0 <= b < builds()) holds
// points b * per_build() ... (b + 1) * per_build() - 1, one per query
// combination. Holds only the config's axes, whatever the grid's size.
// UsageError as grid_size when the count does not fit in 64 bits.
class Grid {
 public:
  // threads_default fills `threads` when the config does not set it.
  Grid(const SweepConfig& config, int threads_default);
  uint64_t size() const { return builds_ * per_build_; }
  uint64_t builds() const { return builds_; }
  uint64_t per_build() const { return per_build_; }
  // Query combination q of build combination b: point b * per_build() + q.
  GridPoint point(uint64_t b, uint64_t q) const;
  // Calls f(point) for every point of build combination b, in order.
  template <class F>
  void for_each_in_build(uint64_t b, F&& f) const {
    for (uint64_t q = 0; q < per_build_; ++q) f(point(b, q));
  }

 private:
  const SweepConfig* config_;
  Params fixed_;
  uint64_t builds_ = 1, per_build_ = 1;
};

// Expands the whole grid in memory (small grids: tests; run_sweep and the
// CLI enumerate a Grid). threads_default as for Grid.
std::vector<BuildGroup> expand_grid(const SweepConfig& config, int threads_default);

// The value `text` (config syntax: 12, 0.5, true, a string) as a parameter
// of `def`'s type; UsageError naming the parameter when it does not fit.
ParamValue parse_param_value(const ParamDef& def, const std::string& text);

}  // namespace pmlab
