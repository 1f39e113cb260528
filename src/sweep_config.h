// Sweep configs: a TOML file naming an experiment kind, its fixed parameters
// and a grid of varied ones, expanded into the points `pmlab sweep` runs.
//
// clang-format off
// ## Sweep configs (pmlab sweep CONFIG.toml)
//
//   name = "fig7"             # required: names the outputs (letters, digits, - _ .)
//   kind = "index"            # required: "index", "scene" or "cachesim" (the kinds below)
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
// Every key must be a parameter of the kind (below); a key appears in one
// table only; a query parameter may be in [fixed] or [query] but not in
// [build], a build parameter in [fixed] or [build] but not in [query];
// arrays are non-empty; values have the parameter's type (an integer is a
// number too; an integer parameter also takes "random:N"; a parameter
// without a default takes "none"). Unset parameters take their defaults.
// `repetitions` is also a build parameter, so it can be an axis.
// `threads` defaults to pmlab sweep's --threads (all cores when 0); the CSV
// shows the count used, so a --resume with another --threads (or on a
// machine with another core count) reruns the points that lack it.
//
// Grid order: build points outer, query points inner; within each table the
// axes in file order, the last axis varying fastest. Points are numbered
// from 0 in this order; --shard i/n runs the points whose number % n == i.
// The first point a run measures is measured once more before that, the
// result dropped: a warm-up (on this VM a process's first 10-20 ms of work
// ran up to 3x slower); not for `cachesim`, whose counts are deterministic.
//
// Kind `index` (M maps of random points, as the paper's Figure 7):
//   build: repetitions, points (N, or "random:N"; default 100000), maps (M, default 1: map m
//     holds N/M points, the first N%M one more, uniform in its own unit cube), index (registry
//     spec, default "jensen"), threads, seed (default 1),
//     payload ("none", "40", "28" or "16", a string; default "none": besides the index, each map
//     keeps an array of that photon record (indexes/photon_records.h) holding each point's photon:
//     its position, a pseudo-random power and direction fixed by seed, map and point; every timed
//     query then reads each neighbour's record, sums its power and, for 40 and 28, tests its
//     direction against a fixed normal, as an estimate does per photon; with "none" the query
//     reads nothing more),
//     locality ("input" or "tree", default "input": the points and their payload in input order;
//     "tree": first reordered into the index's storage order (PointIndex::order(), unchanged when
//     empty) by an untimed build, so a query's neighbours are near in memory; balance times only
//     the builds on the reordered points)
//   query: index_query (query parameters of the back end in spec form, e.g. "flann-kdtree:checks=64";
//     default "none"), queries (default 1000), spread ("all": query i in map i % M, uniform in its
//     cube; "one": all in map 0; default "all"), k (default 50), max_dist (default none)
//   timings: balance (building all M indexes with build_indexes, wall clock, per repetition,
//     after one untimed build that touches the memory first),
//     query (mean seconds per k-NN query, each query timed alone, queries in parallel over
//     `threads`; median/min/max over the repetitions of that mean)
//   figures: recall (approximate back ends against brute; empty for exact ones),
//     nodes, distances (per query; empty when the back end hides them), memory_bytes (the
//     indexes' bytes per point, without the payload), payload_bytes (the payload's bytes per
//     point: the record size, 0 for none), gathered_power (the power summed per query over the
//     neighbours' payload; empty for none: for exact back ends the same with either locality),
//     gathered_facing (neighbours per query facing the normal; empty unless payload 40 or 28)
//
// Kind `scene` (the photon pipeline on a scene):
//   build: repetitions, scene (default "cornell"), photons (20000), seed (1), maps
//     (single|topology|auto, "topology"), alpha (30), seams (false), min_photons (1000), index
//     ("jensen"), threads
//   query: index_query ("none"), k (200), max_dist (default none: 5 % of the scene's diagonal),
//     area (disc|hull), disc (0.1), precompute (false), stride (4), normal_cos (0.9),
//     queries (1000: surface points uniform by area over the non-emitting polygons, fixed seed,
//     front normals), reference ("none", or a file of `pmlab reference`: its points are the
//     queries, `queries` is ignored, and the err_ figures are filled), brute_check (true: the
//     rel_rmse figures, which cost a brute-force search per query; false leaves them empty)
//   timings: trace (traced once per scene/photons/seed/threads, reused by the points that share them:
//     its one time is the median, min and max), partition, balance (the map set's indexes),
//     precompute (Christensen's, every stride-th photon; empty without precompute),
//     estimate (mean seconds per query: the estimate, or the precomputed lookup)
//   figures: rel_rmse (RMS of e_g minus the same photons' estimate with brute in the same maps
//     mode, over the mean of the latter), rel_rmse_single (the same against brute in single mode:
//     topology's difference from the usual method), mean_e (mean e_g), map_count (photon maps built), largest_map (its photons),
//     bytes_per_photon (index + payload of the maps); against the reference (empty without
//     one; src/error_metrics.h, luminance): err_rmse, err_rel_rmse, err_bias (signed),
//     err_rel_bias, err_p95 (95th-percentile relative error), err_bad (NaN, Inf or negative
//     estimates), err_ref_limited (1 when the reference's noise is more than 10 % of the
//     measured MSE), err_ref_se (the reference's RMS standard error over its mean), and
//     err_rel_rmse_R, err_rel_bias_R for R in interior, crease, boundary (empty without such
//     points)
//
// Kind `cachesim` (the index kind's kernels under valgrind's cachegrind, simulated caches;
// src/cachegrind.h, experiments/cache_kernel.cpp):
//   build (every parameter: each point is its own two valgrind runs): repetitions (ignored: the
//     counts are deterministic, each point is simulated once), kernel ("balance": build the M
//     indexes; "lookup": `queries` k-NN queries, query i in map i % M), points (100000), maps (1),
//     index (registry spec passed through to the kernel, "jensen"; brute, jensen or nanoflann:
//     the kernel holds no Embree or FLANN), seed (1), queries (200; cachegrind ran these kernels
//     7 to 12x slower than native here, plus 0.7 s to start), k (500), llc (simulated last-level
//     cache in bytes, 1048576), llc_ways (16),
//     line (64, every cache), d1 (simulated L1 data cache in bytes, 49152: fixed at this
//     machine's 48 KiB rather than read from the environment, so rows compare across machines;
//     not "l1d", an environment column), d1_ways (12), threads (as everywhere:
//     pmlab sweep's --threads; 1: the two runs of a point one after the other, 2 or more: side
//     by side; the kernel itself is single-threaded). The I1 cache is 32 KiB, 8 ways.
//     validate() refuses a geometry cachegrind would refuse (line a power of two >= 16,
//     size / (ways * line) sets a power of two), naming the parameters and the set count.
//     The kernel binary is pmlab-cache-kernel beside pmlab (PMLAB_CACHE_KERNEL overrides);
//     valgrind is PMLAB_VALGRIND or the one on PATH; either missing fails the first build (exit 1)
//     before anything is written.
//   timings: sim (wall seconds of the valgrind run with the kernel), sim_setup (of the
//     --setup-only run); informational, one run each
//   figures: the kernel's counts, = (run with the kernel) - (run with --setup-only), per photon
//     (divided by points) for balance and per query for lookup: ir (instructions), dr (data
//     reads), dw (data writes), d1_misses (D1mr + D1mw), ll_misses (DLmr + DLmw: data misses in
//     the last level); then whole-run totals: kernel_ir, kernel_d1_misses, kernel_ll_misses (the
//     run with the kernel), setup_ir, setup_ll_misses (the --setup-only run)
//
// ## Outputs (DIR = --out, default results/sweeps/<name>/)
//
// DIR/<name>.json: the config as JSON, written (whole) with the first row; neither file exists
// until a point has been measured.
// DIR/<name>.csv: one row per point, each written whole and flushed. Columns, fixed per kind:
// the kind's parameters in the order above, then <timing>_median_s, <timing>_min_s,
// <timing>_max_s for each timing, then the figures, then the environment: cpu, l1d, l2, l3
// (bytes, 0 unknown), cache_source, caches (every level: name:size/line/ways/source, unknown
// line or ways left out, e.g. L1d:48K/64B/12w/cpuid;L2:1M/64B/8w/cpuid;L3:unknown), compiler,
// flags, git, date (UTC ISO 8601). An empty cell is a figure that does not apply (null).
// clang-format on
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pmlab {

enum class ParamType { integer, number, boolean, text };
enum class ParamRole { build, query };

struct ParamDef {
  std::string name;
  ParamType type;
  ParamRole role;
  std::string default_text;  // in config syntax; "none" when the parameter may be absent
};

struct ParamValue {
  ParamType type = ParamType::text;
  bool none = false;  // "none": no value (max_dist without a limit)
  long long integer = 0;
  double number = 0;  // also set for integers
  bool boolean = false;
  std::string str;   // text parameters
  std::string text;  // the CSV form: decimal integer, shortest round-trip number, true/false, text
};

// A full parameter set: one value per definition, in the definitions' order.
class Params {
 public:
  Params() = default;
  Params(const std::vector<ParamDef>* defs, std::vector<ParamValue> values)
      : defs_(defs), values_(std::move(values)) {}
  const std::vector<ParamDef>& defs() const { return *defs_; }
  const std::vector<ParamValue>& values() const { return values_; }
  const ParamValue& get(const std::string& name) const;  // std::logic_error when unknown
  void set(const std::string& name, ParamValue value);
  long long integer(const std::string& name) const { return get(name).integer; }
  double number(const std::string& name) const { return get(name).number; }
  bool boolean(const std::string& name) const { return get(name).boolean; }
  const std::string& str(const std::string& name) const { return get(name).str; }
  bool none(const std::string& name) const { return get(name).none; }
  // "name=text name=text ..." for --dry-run and messages.
  std::string describe() const;

 private:
  const std::vector<ParamDef>* defs_ = nullptr;
  std::vector<ParamValue> values_;
};

struct Axis {
  std::string name;
  std::vector<ParamValue> values;  // one for [fixed]
  long line = 0;
};

struct SweepConfig {
  std::string path;  // for messages
  std::string name, kind, description;
  long long repetitions = 3;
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

// Expands the grid in the documented order. threads_default fills `threads`
// when the config does not set it.
std::vector<BuildGroup> expand_grid(const SweepConfig& config, int threads_default);
size_t grid_size(const SweepConfig& config);

// The value `text` (config syntax: 12, 0.5, true, a string) as a parameter
// of `def`'s type; UsageError naming the parameter when it does not fit.
ParamValue parse_param_value(const ParamDef& def, const std::string& text);

}  // namespace pmlab
