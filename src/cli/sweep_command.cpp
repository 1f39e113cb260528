// pmlab sweep CONFIG.toml: runs a parameter grid (src/study/sweep_config.h
// documents the config and the CSV columns) and appends one CSV row per
// point. pmlab sweep --describe [KIND] lists the kinds (cli/sweep_describe.h).
//
// --dry-run's estimate is each kind's simple cost model (SweepKind::
// estimate_seconds), not a calibration: it tells minutes from hours. A grid
// estimated above kLongSweepSeconds gets a warning with the estimate.
//
// The grid is counted before anything else and enumerated, never held
// (study/sweep_config.h, Grid): above kMaxGridPoints it is refused unless
// --force, and --dry-run streams its lines. Every point is validated before
// the first line is printed or the first point run.
//
// Under an MPI launcher with more than one rank, the run is one sweep over
// the ranks (study/sweep_ranks.h): rank 0 prints and writes; --dry-run
// shows the dispatch order and each rank's estimated share (--ranks N
// previews it without a launcher); --describe and --join run on rank 0
// alone, the other ranks exit 0.
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>
#include <vector>

#include "base/comm.h"
#include "base/error.h"
#include "base/progress.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/sweep_describe.h"
#include "study/environment.h"
#include "study/sweep.h"
#include "study/sweep_ranks.h"

namespace pmlab::cli {

namespace {

constexpr double kLongSweepSeconds = 3600;

struct SweepArgs {
  std::string config, out, shard = "0/1";
  std::vector<std::string> join;
  int ranks = 0;  // --ranks: the dry run's dispatch over this many ranks
  bool resume = false, dry_run = false, describe = false, quick = false, force = false;
};

std::string duration(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(s < 10 ? 2 : 0);
  if (s < 120)
    o << s << " s";
  else if (s < 7200)
    o << s / 60 << " min";
  else
    o << s / 3600 << " h";
  return o.str();
}

// --join: the shards' CSVs into one, checked (study/sweep.h).
void join(const SweepArgs& a, const OutputArgs& out) {
  if (a.resume || a.dry_run || a.shard != "0/1")
    throw UsageError(
        "sweep: --join writes a new CSV from finished shards: no --resume, "
        "--dry-run or --shard with it");
  const SweepConfig config = load_sweep_config(a.config, a.quick);
  std::unique_ptr<SweepKind> kind = make_sweep_kind(config.kind);
  const std::string dir = a.out.empty() ? "results/sweeps/" + config.name : a.out;
  const size_t points = join_sweep_shards(config, *kind, a.join, dir, out.threads);
  const std::string csv = (std::filesystem::path(dir) / (config.name + ".csv")).string();
  if (out.json) {
    Json j;
    j["command"] = "sweep";
    j["name"] = config.name;
    j["joined"] = a.join;
    j["points"] = points;
    j["csv"] = csv;
    return print_json(j);
  }
  std::cerr << "sweep " << config.name << ": " << points << " points joined from " << a.join.size()
            << (a.join.size() == 1 ? " file" : " files") << "\n"
            << csv << "\n";
}

// --dry-run over ranks: the groups in the order rank 0 hands them out, the
// rank each goes to when every estimate is exact, and each rank's share.
void dry_run_ranks(const SweepConfig& config, const SweepKind& kind, const Grid& grid,
                   const SweepOptions& options, int ranks) {
  const SweepPlan plan = plan_sweep(config, kind, grid, options.shard, options.shards, nullptr);
  const DispatchForecast f = forecast_dispatch(plan.groups, ranks);
  double estimate = 0;
  for (size_t i = 0; i < plan.groups.size(); ++i) {
    const SweepGroup& g = plan.groups[i];
    const GridPoint first = grid.point(g.build, g.points.front() - g.build * grid.per_build());
    std::string build;
    for (const Axis& axis : config.build)
      build += (build.empty() ? "" : " ") + axis.name + "=" + first.params.get(axis.name).text;
    std::cout << i + 1 << ": build " << g.build << (build.empty() ? "" : " (" + build + ")") << ", "
              << g.points.size() << (g.points.size() == 1 ? " point" : " points") << " from "
              << g.points.front() << ", estimated " << duration(g.estimate_s) << " -> rank "
              << f.rank_of[i] << "\n";
    estimate += g.estimate_s;
  }
  for (int r = 0; r < ranks; ++r)
    std::cout << "rank " << r << ": " << f.groups[size_t(r)] << " builds, " << f.points[size_t(r)]
              << " points, estimated " << duration(f.seconds[size_t(r)]) << "\n";
  std::cout << plan.in_shard << " points of " << grid.size() << " in " << plan.groups.size()
            << " builds, estimated " << duration(estimate) << " of work, " << duration(f.makespan_s)
            << " on " << ranks << " ranks (a cost model, not a measurement; rank 0 measures too)\n";
}

void run(const SweepArgs& a, const OutputArgs& out) {
  // Rank 0 alone joins and previews; the others have nothing to do.
  if (world().rank() != 0 && (!a.join.empty() || a.dry_run)) return;
  if (a.ranks > 0 && !a.dry_run)
    throw UsageError(
        "sweep: --ranks previews a dispatch with --dry-run; a run takes its ranks "
        "from the launcher (mpirun -np N, srun)");
  if (!a.join.empty()) return join(a, out);
  Stopwatch total;
  SweepOptions options;
  parse_shard(a.shard, options.shard, options.shards);
  options.resume = a.resume;
  options.threads_default = out.threads;
  options.force = a.force;
  const SweepConfig config = load_sweep_config(a.config, a.quick);
  std::unique_ptr<SweepKind> kind = make_sweep_kind(config.kind);
  options.out_dir = a.out.empty() ? "results/sweeps/" + config.name : a.out;

  // Read first, so a bad PMLAB_CACHES is refused (exit 2) even by --dry-run.
  const Environment env = environment();
  // A worker rank measures what rank 0 sends; rank 0 checks and says the rest.
  if (world().rank() != 0) {
    run_sweep_ranks(config, *kind, options, env, world());
    return;
  }
  const Grid grid(config, options.threads_default);  // the count: exit 2 beyond 64 bits
  check_grid_limit(config, grid, options.force);
  // Every point is checked before one is printed or run; the grid is
  // enumerated, not held (--dry-run of a --force'd grid streams its lines).
  double estimate = 0;
  size_t in_shard = 0;
  validate_grid(config, *kind, grid, [&](const GridPoint& p) {
    if (p.index % options.shards != options.shard) return;
    ++in_shard;
    estimate += kind->estimate_seconds(p.params);
  });
  if (estimate > kLongSweepSeconds)
    std::cerr << "sweep: warning: " << config.name << " is estimated at " << duration(estimate)
              << " for " << in_shard << " points (--dry-run lists them; --shard splits them)\n";
  const int ranks = a.ranks > 0 ? a.ranks : world().size();
  if (a.dry_run && ranks > 1) return dry_run_ranks(config, *kind, grid, options, ranks);
  if (a.dry_run) {
    for (uint64_t b = 0; b < grid.builds(); ++b)
      grid.for_each_in_build(b, [&](const GridPoint& p) {
        if (p.index % options.shards == options.shard)
          std::cout << p.index << ": " << p.params.describe() << "\n";
      });
    std::cout << in_shard << " points of " << grid.size() << ", estimated " << duration(estimate)
              << " (a cost model, not a measurement)\n";
    return;
  }

  Progress progress("sweep", in_shard, "points");
  options.on_point = [&] { progress.add(1); };
  const SweepSummary s = world().size() > 1 ? run_sweep_ranks(config, *kind, options, env, world())
                                            : run_sweep(config, *kind, options, env);
  progress.finish();
  if (out.json) {
    Json j;
    j["command"] = "sweep";
    j["threads"] =
        out.threads > 0 ? out.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    j["name"] = config.name;
    j["kind"] = config.kind;
    j["points"] = s.points;
    j["in_shard"] = s.in_shard;
    j["run"] = s.run;
    j["skipped"] = s.skipped;
    j["builds"] = s.builds;
    j["csv"] = s.csv;
    j["time_s"] = {{"total", total.seconds()}, {"measured", s.kind_s}};
    j["harness_s"] = s.total_s - s.kind_s;
    if (!s.ranks.empty()) {
      Json ranks = Json::array();
      for (const SweepRankShare& r : s.ranks)
        ranks.push_back({{"rank", r.rank},
                         {"host", r.host},
                         {"builds", r.groups},
                         {"points", r.points},
                         {"measured_s", r.kind_s}});
      j["ranks"] = ranks;
    }
    return print_json(j);
  }
  std::cerr << "sweep " << config.name << ": " << s.run << " points run, " << s.skipped
            << " skipped (already in the CSV), " << s.builds << " builds, "
            << duration(total.seconds())
            << (s.ranks.empty() ? "" : " on " + std::to_string(s.ranks.size()) + " ranks") << "\n"
            << s.csv << "\n";
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd =
      app.add_subcommand("sweep", "Run a parameter grid from a TOML config: one CSV row per point");
  cmd->add_option("config", args->config,
                  "The sweep config (.toml); with --describe, a kind (default: every kind)");
  cmd->add_option("--out", args->out,
                  "Output directory (default: results/sweeps/<name>/); one sweep at a time "
                  "writes a CSV: another exits 1 naming its host and pid (<name>.csv.lock)");
  cmd->add_flag("--resume", args->resume,
                "Skip the points already in the CSV (refused when it holds a point twice)");
  cmd->add_flag("--dry-run", args->dry_run,
                "Print the points and an estimated time; run and write nothing (over ranks, "
                "or with --ranks N: the builds in dispatch order and each rank's share)");
  cmd->add_option("--ranks", args->ranks,
                  "With --dry-run, the dispatch over N ranks (default: the launcher's; "
                  "without one, 1): the builds in the order rank 0 hands them out and each "
                  "rank's estimated share")
      ->type_name("N")
      ->default_str("")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_flag("--force", args->force,
                "Run (or, with --dry-run, list) a grid of more than 10^6 points; without it "
                "such a grid is refused (exit 2) with its count");
  cmd->add_option("--shard", args->shard, "i/n: run the points whose number % n == i (0-based)");
  cmd->add_option("--join", args->join,
                  "CSV...: join the CSVs of this config's shards (run apart, e.g. as a job "
                  "array) into <out>/<name>.csv in point order, after checking that every "
                  "point is in exactly one of them; runs nothing")
      ->expected(1, -1);
  cmd->add_flag("--describe", args->describe,
                "Print each kind's parameters, timings and figures (--json: as JSON); no config");
  cmd->add_flag("--quick", args->quick,
                "Apply the config's [quick] tables: the same experiment at smaller sizes");
  add_output_args(*cmd, *out);
  cmd->callback([args, out] {
    if (args->describe) {
      if (world().rank() != 0) return;  // rank 0 prints it
      return describe_sweep_kinds(args->config, out->json, std::cout);
    }
    if (args->config.empty()) throw UsageError("sweep: a config is required (or --describe)");
    run(*args, *out);
  });
}

}  // namespace pmlab::cli
