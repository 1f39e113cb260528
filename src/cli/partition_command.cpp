// pmlab partition: the paper's topology partition of a scene's polygons into
// photon maps, its figures, optionally the polygon -> map table, and with
// --photons (or --photons-in) how many photons each map would hold.
//
// time_s.partition covers building the edge table and the partition itself.
#include <iomanip>
#include <iostream>
#include <optional>

#include "base/atomic_file.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/photon_args.h"
#include "cli/pipeline.h"
#include "photon/partition.h"
#include "scene/embree_scene.h"

namespace pmlab::cli {

namespace {

struct PartitionArgs {
  PartitionParams params;
  PhotonArgs photons;
  std::string out;
  bool wants_photons() const {
    return !photons.photons_in.empty() || (photons.photons_flag && photons.photons_flag->count());
  }
};

// The figures of a partition; the envelope (command, threads, time_s) and
// any further figures are the caller's.
Json partition_json(const Scene& scene, const PartitionParams& params, const Partition& p) {
  Json j;
  j["scene"] = scene.source;
  j["alpha"] = params.alpha_deg;
  j["seams"] = params.seams;
  j["unoriented"] = params.unoriented;
  if (params.seams) j["seam_tolerance"] = params.seam_tolerance;
  j["maps"] = p.maps;
  j["polygons"] = p.map_of_polygon.size();
  j["largest_map_polygons"] = p.largest_map_polygons;
  j["degenerate_polygons"] = p.degenerate_polygons;
  j["connected_edges"] = p.connected_edges;
  j["seam_edges"] = p.seam_edges;
  j["inconsistent_edges"] = p.inconsistent_edges;
  if (params.seams) {
    j["seam_overlaps"] = p.seam_overlaps;
    j["inconsistent_seam_edges"] = p.inconsistent_seam_edges;
  }
  return j;
}

std::vector<std::string> winding_warnings(const PartitionParams& params, const Partition& p) {
  const size_t bad = p.inconsistent_edges + p.inconsistent_seam_edges;
  if (bad == 0 || params.unoriented) return {};
  return {"partition: " + std::to_string(bad) +
          " edge(s) are wound inconsistently (their polygons disagree about the front side), so " +
          "those neighbours join only at alpha 180: --unoriented compares |n1 . n2| instead"};
}

void print_summary(std::ostream& os, const Json& j) {
  for (const auto& [key, value] : j.items()) {
    if (key == "command" || key == "time_s" || key == "photons_per_map") continue;
    os << std::left << std::setw(24) << key
       << (value.is_string() ? value.get<std::string>() : value.dump()) << "\n";
  }
  os << std::left << std::setw(24) << "time_s" << j["time_s"].dump() << "\n";
}

void run(const SceneArgs& scene_args, const PartitionArgs& a, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  check_partition_params(a.params);  // before any work or file
  std::vector<NamedPath> inputs = scene_inputs(scene_args);
  inputs.push_back({"--photons-in", a.photons.photons_in});
  check_outputs_are_not_inputs({{"--out", a.out}}, inputs);
  // Opened before the work so that an unwritable path fails at once.
  std::optional<AtomicFile> file;
  if (!a.out.empty()) file.emplace(a.out);

  Scene scene = load_scene(scene_args.scene, scene_args.options());
  const double load_s = total.seconds();
  print_warnings(scene.warnings);

  Stopwatch watch;
  const EdgeTable edges = build_edge_table(scene.mesh);
  const Partition partition = partition_polygons(scene.mesh, edges, a.params);
  const double partition_s = watch.seconds();
  print_warnings(winding_warnings(a.params, partition));

  Json j;
  j["command"] = "partition";
  j["threads"] = limit.threads();
  j.update(partition_json(scene, a.params, partition));
  Json time_s = {{"load", load_s}, {"partition", partition_s}};
  if (a.wants_photons()) {
    Stopwatch trace;
    EmbreeScene embree(scene.mesh);
    const TraceResult traced = obtain_photons(scene, embree, a.photons, 0);
    time_s["trace"] = trace.seconds();
    j["emitted"] = traced.stats.emitted;
    j["stored"] = traced.stats.stored;
    j["photons_per_map"] = photons_per_map(partition, traced.photons);
  }
  if (file) {  // last: a failed trace leaves no file
    write_faces_csv(file->stream(), partition);
    file->commit();
  }
  time_s["total"] = total.seconds();
  j["time_s"] = time_s;
  print_summary(out.json ? std::cerr : std::cout, j);
  if (out.json) print_json(j);
}

}  // namespace

void add_partition_command(CLI::App& app) {
  auto scene_args = std::make_shared<SceneArgs>();
  auto args = std::make_shared<PartitionArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "partition",
      "Split the polygons into photon maps across edges bent by at most --alpha degrees");
  add_scene_args(*cmd, *scene_args);
  add_partition_args(*cmd, args->params);
  cmd->add_option("--out", args->out, "Write the faces CSV (polygon,map) here");
  add_photon_args(*cmd, args->photons);
  add_output_args(*cmd, *out);
  cmd->callback([scene_args, args, out] { run(*scene_args, *args, *out); });
}

}  // namespace pmlab::cli
