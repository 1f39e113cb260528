// pmlab trace: trace photons in a scene, report the throughput and the energy
// bookkeeping, and optionally keep them in a photon file (--out) for
// --photons-in. With --distributed the ranks of an MPI launcher trace shares
// of the paths (photon/distributed_trace.h) and rank 0 gathers them for
// --out, the same file as one process writes; rank 0 alone writes and prints.
#include <algorithm>
#include <iostream>
#include <optional>

#include "base/atomic_file.h"
#include "base/comm.h"
#include "base/error.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/photon_args.h"
#include "photon/distributed_trace.h"
#include "photon/photon_file.h"
#include "photon/pipeline.h"

namespace pmlab::cli {

namespace {

struct TraceArgs {
  std::string out;
  bool distributed = false;
};

// trace_checked's checks for this rank's part, then the distributed trace:
// a rank holds its share of the photons (a margin for the rounds' pieces),
// and rank 0 with --out the whole set besides while it gathers.
TracedShare trace_distributed(Comm& comm, const Scene& scene, const EmbreeScene& embree,
                              const TraceParams& params, bool gather) {
  validate(params);
  check_traceable(scene);
  TraceParams mine = params;
  const size_t ranks = size_t(comm.size());
  mine.photons = params.photons / ranks + params.photons / ranks / 20 + 1;
  if (gather && comm.rank() == 0) mine.photons += params.photons;
  check_photon_memory(mine, 0,
                      "--photons " + std::to_string(params.photons) + " (rank " +
                          std::to_string(comm.rank()) + "'s part: " + std::to_string(mine.photons) +
                          ")");
  return trace_photons_distributed(comm, scene.mesh, embree, params);
}

void run(const SceneArgs& scene_args, const PhotonArgs& photon_args, const TraceArgs& args,
         const OutputArgs& out) {
  Stopwatch total;
  Comm& comm = world();
  if (comm.size() > 1 && !args.distributed)
    throw UsageError("trace under " + std::to_string(comm.size()) +
                     " MPI ranks needs --distributed (each rank traces a share of the paths)");
  if (args.distributed && !photon_args.photons_in.empty())
    throw UsageError("--photons-in reads photons, there is nothing to trace: drop --distributed");
  const bool root = comm.rank() == 0;
  ThreadLimit limit(out.threads);
  if (photon_args.photons_in.empty()) validate(photon_args.params);
  std::vector<NamedPath> inputs = scene_inputs(scene_args);
  inputs.push_back({"--photons-in", photon_args.photons_in});
  check_outputs_are_not_inputs({{"--out", args.out}}, inputs);
  // Opened before the work so that an unwritable path fails at once.
  std::optional<AtomicFile> file;
  if (!args.out.empty() && root) file.emplace(args.out);

  Scene scene = load_scene(scene_args.scene, scene_args.options());
  if (root) print_warnings(scene.warnings);
  EmbreeScene embree(scene.mesh);
  const double load_s = total.seconds();

  Stopwatch trace;
  TraceParams params;
  TraceResult result;
  double trace_s = 0, gather_s = 0;
  Json per_rank;  // distributed: every rank's report, on rank 0
  if (args.distributed) {
    params = photon_args.params;
    TracedShare share = trace_distributed(comm, scene, embree, params, !args.out.empty());
    const TraceStats local = share.local;
    trace_s = trace.seconds();
    if (args.out.empty()) {
      result.stats = share.stats;
    } else {
      Stopwatch gather;
      result = gather_photons(comm, std::move(share), 0);
      gather_s = gather.seconds();
    }
    per_rank = gather_rank_reports(comm, {{"photons_traced", local.stored},
                                          {"paths_traced", local.emitted},
                                          {"trace_s", local.seconds}});
  } else {
    result = obtain_photons(scene, embree, photon_args, 0, &params);
    trace_s = trace.seconds();
  }
  if (!root) return;
  if (file) {
    write_photon_file(file->stream(), scene.mesh, params, result);
    file->commit();
  }

  Json j;
  j["command"] = "trace";
  j["threads"] = limit.threads();
  j["scene"] = scene.source;
  j["photons"] = params.photons;
  j["seed"] = params.seed;
  j["map"] = map_kind_name(params.map);
  j["max_depth"] = params.max_depth;
  j["batch"] = params.batch;
  j["photons_in"] = photon_args.photons_in.empty() ? Json(nullptr) : Json(photon_args.photons_in);
  j["out"] = args.out.empty() ? Json(nullptr) : Json(args.out);
  j.update(trace_json(result.stats));
  j["time_s"] = {{"load", load_s}, {"trace", trace_s}, {"total", total.seconds()}};
  if (args.distributed) {
    j["time_s"]["gather"] = gather_s;
    // The shape irradiance --distributed reports too (experiments/run scale reads it).
    j["distributed"] = {{"ranks", comm.size()}, {"per_rank", per_rank}};
  }

  std::ostream& text = out.json ? std::cerr : std::cout;
  text << "trace: " << scene.source << ", " << map_kind_name(params.map)
       << " map: " << trace_summary(result.stats) << "\n";
  for (const Json& r : per_rank) {
    const Json& peak = r["peak_rss_bytes"];
    text << "trace: rank " << r["rank"] << " (" << r["host"].get<std::string>()
         << "): " << r["photons_traced"] << " photons from " << r["paths_traced"] << " paths in "
         << r["trace_s"] << " s, " << r["bytes_sent"] << " B sent, " << r["bytes_received"]
         << " B received, peak RSS "
         << (peak.is_null() ? "unknown" : std::to_string(peak.get<uint64_t>() >> 20) + " MiB")
         << "\n";
  }
  if (file) text << "trace: wrote " << args.out << "\n";
  if (out.json) print_json(j);
}

}  // namespace

void add_trace_command(CLI::App& app) {
  auto scene_args = std::make_shared<SceneArgs>();
  auto photon_args = std::make_shared<PhotonArgs>();
  auto args = std::make_shared<TraceArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "trace", "Trace photons: throughput, energy bookkeeping, and a photon file (--out)");
  add_scene_args(*cmd, *scene_args);
  add_photon_args(*cmd, *photon_args);
  cmd->add_option("--out", args->out, "Write the photons here (a .pmph photon file)");
  add_distributed_flag(*cmd, args->distributed);
  add_output_args(*cmd, *out);
  cmd->callback([=] { run(*scene_args, *photon_args, *args, *out); });
}

}  // namespace pmlab::cli
