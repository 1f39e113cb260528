// pmlab trace: trace photons in a scene, report the throughput and the energy
// bookkeeping, and optionally keep them in a photon file (--out) for
// --photons-in. With --distributed the ranks of an MPI launcher trace shares
// of the paths (photon/distributed_trace.h) and rank 0 gathers them for
// --out, the same file as one process writes; rank 0 alone writes and prints.
#include <algorithm>
#include <cstring>
#include <iostream>
#include <optional>

#include "base/atomic_file.h"
#include "base/comm.h"
#include "base/error.h"
#include "base/resident_memory.h"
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

// What each rank reports of a distributed trace.
struct RankReport {
  uint64_t photons = 0, paths = 0;  // its share
  double trace_s = 0;
  uint64_t bytes_sent = 0, bytes_received = 0;
  uint64_t peak_rss = 0;  // 0: unknown
  char host[64] = {};
};

RankReport rank_report(const Comm& comm, const TraceStats& local) {
  RankReport r;
  r.photons = local.stored, r.paths = local.emitted, r.trace_s = local.seconds;
  r.bytes_sent = comm.bytes_sent(), r.bytes_received = comm.bytes_received();
  r.peak_rss = peak_resident_bytes().value_or(0);
  std::strncpy(r.host, comm.host().c_str(), sizeof r.host - 1);
  return r;
}

Json to_json(int rank, const RankReport& r) {
  return {{"rank", rank},
          {"host", r.host},
          {"photons_traced", r.photons},
          {"paths_traced", r.paths},
          {"trace_s", r.trace_s},
          {"bytes_sent", r.bytes_sent},
          {"bytes_received", r.bytes_received},
          {"peak_rss_bytes", r.peak_rss ? Json(r.peak_rss) : Json(nullptr)}};
}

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
  std::vector<RankReport> reports;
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
    const std::vector<Bytes> got =
        comm.gather(to_bytes(std::vector<RankReport>{rank_report(comm, local)}), 0);
    for (const Bytes& b : got) reports.push_back(from_bytes<RankReport>(b).at(0));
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
    Json per_rank = Json::array();
    for (size_t r = 0; r < reports.size(); ++r) per_rank.push_back(to_json(int(r), reports[r]));
    j["distributed"] = {{"ranks", comm.size()}, {"per_rank", per_rank}};
  }

  std::ostream& text = out.json ? std::cerr : std::cout;
  text << "trace: " << scene.source << ", " << map_kind_name(params.map)
       << " map: " << trace_summary(result.stats) << "\n";
  for (size_t r = 0; r < reports.size(); ++r) {
    const RankReport& rr = reports[r];
    text << "trace: rank " << r << " (" << rr.host << "): " << rr.photons << " photons from "
         << rr.paths << " paths in " << rr.trace_s << " s, " << rr.bytes_sent << " B sent, "
         << rr.bytes_received << " B received, peak RSS "
         << (rr.peak_rss ? std::to_string(rr.peak_rss / (1 << 20)) + " MiB" : "unknown") << "\n";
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
