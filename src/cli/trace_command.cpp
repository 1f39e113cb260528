// pmlab trace: trace photons in a scene, report the throughput and the energy
// bookkeeping, and optionally keep them in a photon file (--out) for
// --photons-in.
#include <iostream>
#include <optional>

#include "base/atomic_file.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/photon_args.h"
#include "photon/photon_file.h"

namespace pmlab::cli {

namespace {

struct TraceArgs {
  std::string out;
};

void run(const SceneArgs& scene_args, const PhotonArgs& photon_args, const TraceArgs& args,
         const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  if (photon_args.photons_in.empty()) validate(photon_args.params);
  std::vector<NamedPath> inputs = scene_inputs(scene_args);
  inputs.push_back({"--photons-in", photon_args.photons_in});
  check_outputs_are_not_inputs({{"--out", args.out}}, inputs);
  // Opened before the work so that an unwritable path fails at once.
  std::optional<AtomicFile> file;
  if (!args.out.empty()) file.emplace(args.out);

  Scene scene = load_scene(scene_args.scene, scene_args.options());
  print_warnings(scene.warnings);
  EmbreeScene embree(scene.mesh);
  const double load_s = total.seconds();

  Stopwatch trace;
  TraceParams params;
  TraceResult result = obtain_photons(scene, embree, photon_args, 0, &params);
  const double trace_s = trace.seconds();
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

  std::ostream& text = out.json ? std::cerr : std::cout;
  text << "trace: " << scene.source << ", " << map_kind_name(params.map)
       << " map: " << trace_summary(result.stats) << "\n";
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
  add_output_args(*cmd, *out);
  cmd->callback([=] { run(*scene_args, *photon_args, *args, *out); });
}

}  // namespace pmlab::cli
