#include "cli/pipeline.h"

#include <cmath>
#include <sstream>

#include "base/comm.h"
#include "base/error.h"
#include "base/stopwatch.h"
#include "cli/integer_option.h"
#include "photon/photon_exchange.h"

namespace pmlab::cli {

void add_partition_args(CLI::App& cmd, PartitionParams& p) {
  cmd.add_option("--alpha", p.alpha_deg,
                 "Crease angle in degrees, [0, 180]: neighbours whose normals differ by at most "
                 "this share a map (ignored by --maps single)");
  cmd.add_flag("--seams", p.seams,
               "Also join neighbours whose boundary edges overlap along a line without sharing "
               "vertices (T-junctions, unwelded seams)");
  cmd.add_flag("--unoriented", p.unoriented,
               "Compare |n1 . n2|: neighbours wound the other way still join");
  cmd.add_option("--seam-tolerance", p.seam_tolerance,
                 "With --seams: how close edges must lie, as a fraction of the bounding-box "
                 "diagonal");
}

void add_pipeline_args(CLI::App& cmd, PipelineArgs& a) {
  PipelineParams& p = a.params;
  add_scene_args(cmd, a.scene);
  add_photon_args(cmd, a.photons);
  cmd.add_option("--maps", a.mode,
                 "single (one map), topology (one per partition, the paper), auto (own maps "
                 "only for partitions of at least --min-photons) or merged (topology, then maps "
                 "of fewer than --merge-below x k photons merge across their smallest crease)");
  add_partition_args(cmd, p.partition);
  add_integer_option(cmd, "--min-photons", p.maps.min_photons,
                     "auto: a partition with fewer photons goes to the shared map");
  cmd.add_option("--merge-below", p.maps.merge_below,
                 "merged: a map with fewer than ceil(this x --k) photons merges into a neighbour "
                 "(>= 0; 0 merges nothing); merged maps use the shared-map filters");
  cmd.add_option("--index", p.maps.index, "Index back end of every map (see pmlab knn --help)");
  add_integer_option(cmd, "--k", p.estimate.k, "Photons per estimate");
  a.max_dist_flag =
      cmd.add_option("--max-dist", p.estimate.max_dist,
                     "Search radius in scene units (default: " +
                         std::to_string(int(100 * kDefaultMaxDistFraction)) +
                         " % of the scene's bounding-box diagonal)")
          ->default_str(std::to_string(int(100 * kDefaultMaxDistFraction)) + " % of the diagonal");
  cmd.add_option("--area", a.area,
                 "disc (pi r^2, r the k-th distance), hull (convex hull of the photons on the "
                 "tangent plane, the hull's own photons not counted) or surface (the area of "
                 "the map's polygons inside the ball of radius r; in shared maps only those "
                 "passing the disc and --normal-cos filters, as the photons)");
  cmd.add_option(
      "--disc", p.estimate.disc,
      "Shared maps: drop photons farther than this fraction of r from the tangent plane");
  add_integer_option(cmd, "--min-count", p.estimate.min_count,
                     "Estimates from fewer contributing photons are zero");
  add_integer_option(cmd, "--stride", p.precomputation.stride,
                     "Precompute the irradiance at every stride-th photon (tracer order)");
  add_distributed_flag(cmd, a.distributed);
  cmd.add_option("--normal-cos", p.estimate.normal_cos,
                 "Shared maps: a precomputed photon answers a lookup when n . n_query >= this; "
                 "with --area surface, photons and polygons count when their polygon's n . "
                 "n_query >= this");
}

void check_distribution(const PipelineArgs& a) {
  const int ranks = world().size();
  if (ranks > 1 && !a.distributed)
    throw UsageError("this command runs under an MPI launcher with " + std::to_string(ranks) +
                     " ranks: add --distributed to divide its work among them");
  if (ranks > 1 && a.params.maps.mode == MapMode::single)
    throw UsageError("--maps single cannot be distributed over " + std::to_string(ranks) +
                     " ranks: one map cannot be split by partition (use --maps topology, auto or "
                     "merged; docs/pipeline.md, \"Distributed maps\")");
}

std::unique_ptr<Pipeline> load_stage(PipelineArgs& a) {
  PipelineParams& p = a.params;
  p.maps.mode = parse_map_mode(a.mode);
  check_distribution(a);
  p.estimate.area = parse_area_method(a.area);
  p.scene = a.scene.scene;
  p.scene_options = a.scene.options();
  p.trace = a.photons.params;
  if (a.photons.photons_in.empty()) validate(p.trace);
  // A --max-dist given is checked as given; absent, it is 0: the default.
  if (a.max_dist_flag && a.max_dist_flag->count() > 0)
    validate(p.estimate);
  else
    p.estimate.max_dist = 0;
  std::unique_ptr<Pipeline> pipeline = pmlab::load_stage(p);
  print_warnings(pipeline->scene.warnings);
  return pipeline;
}

void run_photon_stages(Pipeline& p, const PipelineArgs& a) {
  if (a.distributed) {
    Comm& comm = world();
    Stopwatch trace;
    TracedShare share = a.photons.photons_in.empty()
                            ? trace_distributed_checked(
                                  comm, p.scene, *p.embree, a.photons.params, p.bytes_per_photon,
                                  "--photons " + std::to_string(a.photons.params.photons))
                            : share_of(comm, obtain_photons(p.scene, *p.embree, a.photons,
                                                            p.bytes_per_photon, &p.trace_params));
    if (a.photons.photons_in.empty()) p.trace_params = a.photons.params;
    const double traced = p.seconds["trace"] = trace.seconds();
    distributed_map_stages(comm, p, a.params, std::move(share));
    p.distributed->mine.trace = traced;
    return;
  }
  Stopwatch trace;
  p.traced = obtain_photons(p.scene, *p.embree, a.photons, p.bytes_per_photon, &p.trace_params);
  p.seconds["trace"] = trace.seconds();
  map_stages(p, a.params);
}

namespace {

Json per_photon(double bytes, size_t photons) {
  return photons ? Json(bytes / double(photons)) : Json(nullptr);
}

}  // namespace

Json pipeline_json(const Pipeline& p, const PipelineArgs& a) {
  const PhotonMapSet& maps = *p.maps;
  const PipelineParams& params = a.params;
  Json j;
  j["scene"] = p.scene.source;
  j["mode"] = map_mode_name(params.maps.mode);
  const MapFigures& f = p.figures;
  j["index"] = f.index_spec;
  j["alpha"] = params.partition.alpha_deg;
  j["seams"] = params.partition.seams;
  j["maps"] = maps.maps();
  j["partitions"] = p.partition.maps;
  j["emitted"] = p.traced.stats.emitted;
  j["stored"] = p.traced.stats.stored;
  if (params.maps.mode == MapMode::automatic) {
    const AutoChoice& c = maps.auto_choice();
    j["auto"] = {{"chose", c.chose},
                 {"reason", c.reason},
                 {"min_photons", params.maps.min_photons},
                 {"own_maps", c.own_maps},
                 {"shared_partitions", c.shared_partitions},
                 {"shared_photons", c.shared_photons}};
  }
  if (p.merge) {
    const MergeRecord& m = *p.merge;
    j["merge"] = {{"merge_below", params.maps.merge_below},
                  {"min_photons", m.min_photons},
                  {"partitions", m.partitions},
                  {"maps_before", m.maps_before},
                  {"maps_after", m.maps_after},
                  {"merges", m.merges},
                  {"empty_merged", m.empty_merged},
                  {"small_left", m.small_left},
                  {"largest_crease_deg", m.merges ? Json(m.largest_crease_deg) : Json(nullptr)}};
  }
  j["largest_map_photons"] = f.largest_map;
  j["k"] = params.estimate.k;
  j["max_dist"] = params.estimate.max_dist;
  j["area"] = area_method_name(params.estimate.area);
  j["trace"] = trace_json(p.traced.stats);
  const size_t n = f.photons;
  j["bytes_per_photon"] = {{"index", per_photon(double(f.index_bytes), n)},
                           {"payload", per_photon(double(f.payload_bytes), n)},
                           {"total", per_photon(double(f.index_bytes + f.payload_bytes), n)}};
  if (p.precomputed) {
    const size_t pre = f.precomputed;
    j["precompute"] = {{"stride", params.precomputation.stride},
                       {"photons", pre},
                       {"payload_bytes_per_photon",
                        {{"single", PrecomputedIrradiance::payload_bytes(true)},
                         {"topology", PrecomputedIrradiance::payload_bytes(false)}}},
                       {"bytes_per_photon",
                        {{"index", per_photon(double(f.precomputed_index_bytes), pre)},
                         {"payload", per_photon(double(f.precomputed_payload_bytes), pre)}}}};
  }
  return j;
}

Json distributed_json(const Pipeline& p) {
  const RankRecord& m = p.distributed->mine;
  const Json per_rank =
      gather_rank_reports(*p.distributed->comm, {{"photons_traced", m.photons_traced},
                                                 {"photons_received", m.photons_received},
                                                 {"maps_owned", m.maps_owned},
                                                 {"photons_owned", m.photons_owned},
                                                 {"map_bytes", m.map_bytes},
                                                 {"time_s",
                                                  {{"trace", m.trace},
                                                   {"exchange", m.exchange},
                                                   {"balance", m.balance},
                                                   {"precompute", m.precompute},
                                                   {"estimate", m.estimate}}}});
  if (per_rank.is_null()) return nullptr;
  uint64_t most_owned = 0, owned = 0, largest_peak = 0;
  for (const Json& r : per_rank) {
    most_owned = std::max(most_owned, r["photons_owned"].get<uint64_t>());
    owned += r["photons_owned"].get<uint64_t>();
    if (!r["peak_rss_bytes"].is_null())
      largest_peak = std::max(largest_peak, r["peak_rss_bytes"].get<uint64_t>());
  }
  const double mean = double(owned) / double(per_rank.size());
  return {
      {"ranks", per_rank.size()},
      {"per_rank", per_rank},
      {"photons_owned_max_over_mean", mean > 0 ? Json(double(most_owned) / mean) : Json(nullptr)},
      {"largest_rank_peak_rss_bytes", largest_peak ? Json(largest_peak) : Json(nullptr)}};
}

Json stage_seconds_json(const StageSeconds& seconds) {
  Json j = Json::object();
  for (const auto& [stage, s] : seconds.stages) j[stage] = s;
  return j;
}

std::string pipeline_summary(const Pipeline& p) {
  std::ostringstream s;
  s << trace_summary(p.traced.stats) << "\n"
    << p.partition.maps << " partitions, " << p.maps->maps() << " photon maps ("
    << map_mode_name(p.maps->mode()) << ")";
  if (p.maps->mode() == MapMode::automatic) s << ": " << p.maps->auto_choice().reason;
  if (p.merge) s << ": " << merge_summary(*p.merge);
  s << "\n";
  return s.str();
}

}  // namespace pmlab::cli
