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
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>
#include <vector>

#include "base/error.h"
#include "base/progress.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/sweep_describe.h"
#include "study/environment.h"
#include "study/sweep.h"

namespace pmlab::cli {

namespace {

constexpr double kLongSweepSeconds = 3600;

struct SweepArgs {
  std::string config, out, shard = "0/1";
  std::vector<std::string> join;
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

void run(const SweepArgs& a, const OutputArgs& out) {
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
  const SweepSummary s = run_sweep(config, *kind, options, env);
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
    return print_json(j);
  }
  std::cerr << "sweep " << config.name << ": " << s.run << " points run, " << s.skipped
            << " skipped (already in the CSV), " << s.builds << " builds, "
            << duration(total.seconds()) << "\n"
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
                "Print the points and an estimated time; run and write nothing");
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
    if (args->describe) return describe_sweep_kinds(args->config, out->json, std::cout);
    if (args->config.empty()) throw UsageError("sweep: a config is required (or --describe)");
    run(*args, *out);
  });
}

}  // namespace pmlab::cli
