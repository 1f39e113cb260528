// The sweep engine: experiment kinds behind one interface, a registry of
// them (src/study/kinds/registry.cpp), and the runner that expands a
// config's grid, builds once per build point, measures every query point of
// it and appends one CSV row per point (sweep_config.h describes the config;
// `pmlab sweep --describe` each kind's parameters, timings and figures).
//
// A kind is one file in src/study/kinds/ and one line of the registry: it
// declares its parameters once (a ParamTable over its point struct,
// sweep_params.h), its timings and figures as named fields, and derives from
// SweepKindOf<Point, Timings, Figures>, which reads every point as a Point.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "study/environment.h"
#include "study/sweep_config.h"
#include "study/sweep_params.h"

namespace pmlab {

// What one grid point measured, in the kind's column order: seconds per
// repetition for each timing (empty: does not apply), and each figure.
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
  // In CSV column order; the same (static) objects for every instance of a kind.
  virtual const std::vector<ParamDef>& params() const = 0;
  virtual const std::vector<ColumnDef>& timings() const = 0;
  virtual const std::vector<ColumnDef>& figures() const = 0;
  // ParamError naming the parameter (its TOML key) when a point's values are
  // out of range (run_sweep checks every point before any work; see
  // validate_point).
  virtual void validate(const Params& point) const = 0;
  // Does the build-time work (timed `repetitions` times where it is a timing).
  virtual std::unique_ptr<SweepBuild> build(const Params& build) = 0;
  // A rough model of one point's seconds, for --dry-run and the warning.
  virtual double estimate_seconds(const Params& point) const = 0;
  // Whether the runner measures the first point once, untimed, before it
  // counts (run_sweep): false for a kind whose figures are not timings.
  virtual bool needs_warm_up() const { return true; }
};

// A kind that reads each point as its struct Point (a ParamTable<Point>)
// and reports its timings and figures as the named fields of Timings and
// Figures.
template <class Point, class Timings, class Figures>
class SweepKindOf : public SweepKind {
 public:
  struct Result {
    Timings timings;
    Figures figures;
  };
  class Build {
   public:
    virtual ~Build() = default;
    virtual Result run(const Point& point) = 0;
  };

  const std::vector<ParamDef>& params() const final { return params_.defs(); }
  const std::vector<ColumnDef>& timings() const final { return timings_.defs(); }
  const std::vector<ColumnDef>& figures() const final { return figures_.defs(); }
  void validate(const Params& point) const final { check(params_.read(point)); }
  std::unique_ptr<SweepBuild> build(const Params& point) final {
    return std::make_unique<Erased>(*this, make_build(params_.read(point)));
  }
  double estimate_seconds(const Params& point) const final { return estimate(params_.read(point)); }

 protected:
  SweepKindOf(const ParamTable<Point>& params, const TimingTable<Timings>& timings,
              const FigureTable<Figures>& figures)
      : params_(params), timings_(timings), figures_(figures) {}
  // ParamError naming the parameter (the table's name) for a bad value.
  virtual void check(const Point& point) const = 0;
  virtual std::unique_ptr<Build> make_build(const Point& point) = 0;
  virtual double estimate(const Point& point) const = 0;

 private:
  class Erased : public SweepBuild {
   public:
    Erased(const SweepKindOf& kind, std::unique_ptr<Build> build)
        : kind_(kind), build_(std::move(build)) {}
    Measurement run(const Params& point) override {
      const Result r = build_->run(kind_.params_.read(point));
      return {kind_.timings_.values(r.timings), kind_.figures_.values(r.figures)};
    }

   private:
    const SweepKindOf& kind_;
    std::unique_ptr<Build> build_;
  };

  const ParamTable<Point>& params_;
  const TimingTable<Timings>& timings_;
  const FigureTable<Figures>& figures_;
};

// Calls f; a UsageError it throws (a library's ParamError naming a
// parameter of its own, or a plain one, as make_index's) becomes a
// ParamError naming `key`, unless it names `key` already.
template <class F>
void for_key(const std::string& key, F&& f) {
  try {
    f();
  } catch (const ParamError& e) {
    if (e.param() == key) throw;
    throw ParamError(key, std::string(": ") + e.what());
  } catch (const UsageError& e) {
    throw ParamError(key, std::string(": ") + e.what());
  }
}

// A file a parameter names that cannot be read (exit 1, as any input):
// validate_point names the TOML key, file and line as for a ParamError.
class ParamInputError : public InputError {
 public:
  ParamInputError(std::string param, std::string detail)
      : InputError(param + detail), param_(std::move(param)), detail_(std::move(detail)) {}
  const std::string& param() const { return param_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string param_, detail_;
};

// A kind's checks that cost (an index made from its spec, a scene built, a
// file opened) run once per distinct value, not once per grid point: a
// million-point grid of a few distinct values validates in seconds.
class CheckOnce {
 public:
  // Runs check() unless `key` passed before; an exception leaves it unmarked.
  template <class F>
  void operator()(const std::string& key, F&& check) const {
    if (passed_.count(key)) return;
    check();
    passed_.insert(key);
  }

 private:
  mutable std::set<std::string> passed_;
};

// The registry: every kind, in the order --describe lists them.
struct SweepKindInfo {
  std::string name;
  std::string summary;  // one or two sentences (--describe)
  std::unique_ptr<SweepKind> (*make)();
};
const std::vector<SweepKindInfo>& sweep_kind_registry();

// The registry's names: "index", "scene", "cachesim".
const std::vector<std::string>& sweep_kinds();
// UsageError listing the kinds for an unknown name.
const SweepKindInfo& sweep_kind_info(const std::string& kind);
std::unique_ptr<SweepKind> make_sweep_kind(const std::string& kind);
// The parameters of a kind (the same as make_sweep_kind(kind)->params()).
const std::vector<ParamDef>& sweep_kind_params(const std::string& kind);

// The median, min and max of a timing (nullopt when empty).
struct TimingSummary {
  double median = 0, min = 0, max = 0;
};
std::optional<TimingSummary> summarize(std::vector<double> seconds);

// The CSV header of a kind: its parameters, <timing>_median_s, _min_s,
// _max_s and _reps_s for each timing, its figures, then
// sweep_environment_columns().
std::vector<std::string> sweep_columns(const SweepKind& kind);
// cpu, l1d, l2, l3 (bytes, 0 unknown), cache_source, caches, compiler,
// flags, libraries, git, date, host, rank (study/environment.h).
const std::vector<std::string>& sweep_environment_columns();
// The separator of a <timing>_reps_s cell: each repetition's seconds, in
// order, as the other numbers are written (9 significant digits).
constexpr const char* kRepSeparator = ";";

// A sweep CSV read back (`pmlab stats`): which registered kind wrote it
// (its header is sweep_columns() of that kind), and each row's parameter
// texts and raw timings.
struct SweepCsvRow {
  long line = 0;
  std::vector<std::string> params;               // in the kind's order
  std::vector<std::vector<double>> repetitions;  // per timing; empty: does not apply
};
struct SweepCsv {
  std::string path, kind;
  std::vector<std::string> params, timings;  // names
  std::vector<SweepCsvRow> rows;
};
// InputError naming the file: unreadable, a header that is no kind's
// (listing the kinds), a header of a CSV written before the _reps_s columns
// (saying the sweep must be re-run), a cell that does not parse (its line and
// column), a row cut short.
SweepCsv read_sweep_csv(const std::string& path);

// kind.validate(point), a ParamError becoming a UsageError that names the
// TOML key with the config file and the line that sets it:
// "fig7.toml:14: k = 0: must be at least 1 (point ...)"; another error
// (UsageError, InputError) keeps its type and gains the " (point ...)".
void validate_point(const SweepConfig& config, const SweepKind& kind, const Params& point);

// The most points a sweep runs or lists without --force.
constexpr uint64_t kMaxGridPoints = 1000000;
// UsageError naming the config and the count when the grid has more than
// kMaxGridPoints points, unless force.
void check_grid_limit(const SweepConfig& config, const Grid& grid, bool force);
// validate_point for every point of the grid, in order, before any work;
// then f(point) for each (nullptr: none), e.g. the estimate.
void validate_grid(const SweepConfig& config, const SweepKind& kind, const Grid& grid,
                   const std::function<void(const GridPoint&)>& f = nullptr);

struct SweepOptions {
  std::string out_dir;  // holds <name>.csv and <name>.json
  bool resume = false;
  size_t shard = 0, shards = 1;
  int threads_default = 0;  // for `threads`; 0: all cores
  bool force = false;       // run a grid of more than kMaxGridPoints points
  // Called after each point is written (the CLI's progress bar).
  std::function<void()> on_point;
};

// What one rank did in a sweep over ranks (study/sweep_ranks.h).
struct SweepRankShare {
  int rank = 0;
  std::string host;
  size_t groups = 0, points = 0;  // builds and points it measured
  double kind_s = 0;              // its time inside build and run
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
  std::vector<SweepRankShare> ranks;  // a sweep over ranks only, in rank order
};

// Runs the points of this shard that the CSV does not hold yet, holding
// the lock DIR/<name>.csv.lock (base/file_lock.h) for the whole run: a
// second writer of the same CSV gets InputError naming the holder's host
// and pid, and the CSV is left as it is. InputError when the output cannot
// be written, or when resume finds a point twice in the CSV (naming the
// line); UsageError when the CSV exists with rows and resume is off, or when
// its header differs from this kind's, or as check_grid_limit; a ParamError
// of a point as validate_point says. Every point is validated before the
// lock is taken or any file touched.
SweepSummary run_sweep(const SweepConfig& config, SweepKind& kind, const SweepOptions& options,
                       const Environment& env);

// ---- The pieces run_sweep is made of, shared with the sweep over ranks
// (study/sweep_ranks.h).

// The CSV of a sweep with its one writer: creates the output directory,
// takes the lock and reads what the CSV holds (refusing as run_sweep says),
// cuts a row a kill left short; write() appends one whole row (the JSON copy
// of the config and the header first, with the first row).
class SweepOutput {
 public:
  SweepOutput(const SweepConfig& config, const SweepKind& kind, const SweepOptions& options);
  ~SweepOutput();
  SweepOutput(const SweepOutput&) = delete;
  SweepOutput& operator=(const SweepOutput&) = delete;
  const std::string& csv() const;
  // Whether the CSV holds the point (or it was marked).
  bool done(const Params& point) const;
  void mark_done(const Params& point);
  // One row, as one write() (a kill leaves at most this row cut).
  void write(const std::string& line);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Whether the grid holds some points twice: a threads axis with 0 and this
// machine's core count (each is run and written once).
bool grid_may_repeat(const SweepConfig& config);

// Builds and measures points as run_sweep does, one build at a time: the
// first build of a run is preceded by a warm-up when the kind needs one.
class SweepMeasurer {
 public:
  SweepMeasurer(const SweepConfig& config, SweepKind& kind, const Environment& env);
  // Warms up (the first time) and builds for `first`, a point of the build.
  void start_build(const Params& first);
  // Measures p with the build started last: its CSV line, newline ended.
  std::string measure(const GridPoint& p);
  double kind_s() const { return kind_s_; }
  size_t builds() const { return builds_; }

 private:
  const SweepConfig& config_;
  SweepKind& kind_;
  std::vector<std::string> env_cells_;
  std::unique_ptr<SweepBuild> build_;
  bool warmed_ = false;
  double kind_s_ = 0;
  size_t builds_ = 0;
};

// Joins the CSVs that shards of one sweep wrote (--shard i/n, in separate
// jobs: a job array) into out_dir/<name>.csv, every row as written, in
// point order: the file one process would have written, rows aside from
// their times and host. Checked first, nothing written otherwise: every
// file has this sweep's header (UsageError as run_sweep's), every row is a
// point of the grid (InputError naming file and line) and no point is in two
// rows (naming both), and every point of the grid is there (InputError
// counting the missing and naming the first ones). UsageError when the
// output exists. Returns the points joined.
size_t join_sweep_shards(const SweepConfig& config, const SweepKind& kind,
                         const std::vector<std::string>& csvs, const std::string& out_dir,
                         int threads_default);

// "i/n", 0 <= i < n: UsageError naming --shard otherwise.
void parse_shard(const std::string& text, size_t& shard, size_t& shards);

}  // namespace pmlab
