#include "cli/pipeline.h"

#include <cmath>
#include <sstream>

#include "scene/edge_table.h"
#include "base/error.h"
#include "base/points_csv.h"
#include "indexes/registry.h"
#include "base/stopwatch.h"

namespace pmlab::cli {

namespace {

// CLI11 2.1 reads "-1" into an unsigned option as 2^64 - 1 (--k -1 would
// search every photon, --stride -1 precompute almost none): refuse a sign.
const CLI::Validator kUnsigned(
    [](std::string& text) {
      return !text.empty() && text[0] == '-' ? "must be a whole number >= 0, got " + text
                                             : std::string();
    },
    "");

// Bytes a point of this back end's index takes, measured on a build of 4096
// random points (back ends differ by an order of magnitude: 0 for brute,
// over 100 for embree and FLANN's forests).
double index_bytes_per_point(const std::string& spec) {
  std::unique_ptr<PointIndex> index = make_index(spec);
  const std::vector<Vec3f> sample = random_points(4096, 1);
  index->build(sample.data(), sample.size());
  return double(index->memory_bytes()) / double(sample.size());
}

}  // namespace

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
  add_scene_args(cmd, a.scene);
  add_photon_args(cmd, a.photons);
  cmd.add_option("--maps", a.mode,
                 "single (one map), topology (one per partition, the paper) or auto (own maps "
                 "only for partitions of at least --min-photons)");
  add_partition_args(cmd, a.partition);
  cmd.add_option("--min-photons", a.maps.min_photons,
                 "auto: a partition with fewer photons goes to the shared map")
      ->check(kUnsigned);
  cmd.add_option("--index", a.maps.index, "Index back end of every map (see pmlab knn --help)");
  cmd.add_option("--k", a.estimate.k, "Photons per estimate")->check(kUnsigned);
  a.max_dist_flag = cmd.add_option("--max-dist", a.estimate.max_dist,
                                   "Search radius in scene units (default: 5 % of the scene's "
                                   "bounding-box diagonal)")
                        ->default_str("5 % of the diagonal");
  cmd.add_option("--area", a.area,
                 "disc (pi r^2, r the k-th distance) or hull (convex hull of the photons on the "
                 "tangent plane, the hull's own photons not counted)");
  cmd.add_option(
      "--disc", a.estimate.disc,
      "Shared maps: drop photons farther than this fraction of r from the tangent plane");
  cmd.add_option("--min-count", a.estimate.min_count,
                 "Estimates from fewer contributing photons are zero")
      ->check(kUnsigned);
  cmd.add_option("--stride", a.precompute.stride,
                 "Precompute the irradiance at every stride-th photon (tracer order)")
      ->check(kUnsigned);
  cmd.add_option("--normal-cos", a.precompute.normal_cos,
                 "Shared maps: a precomputed photon answers a lookup when n . n_query >= this");
}

std::unique_ptr<Pipeline> load_stage(PipelineArgs& a, bool precompute) {
  a.maps.mode = parse_map_mode(a.mode);
  a.estimate.area = parse_area_method(a.area);
  check_partition_params(a.partition);
  validate(a.precompute);
  const double index_bytes = index_bytes_per_point(a.maps.index);  // and a bad spec fails now
  if (a.photons.photons_in.empty()) validate(a.photons.params);
  // Every estimate flag now; the default --max-dist waits for the scene's size.
  const bool max_dist_given = a.max_dist_flag && a.max_dist_flag->count() > 0;
  EstimateParams estimate = a.estimate;
  if (!max_dist_given) estimate.max_dist = 1;
  validate(estimate);

  auto p = std::make_unique<Pipeline>();
  // The map's payload and index, and a stride-th of a precomputed photon and its index.
  const size_t pre_payload = PrecomputedIrradiance::payload_bytes(a.maps.mode != MapMode::topology);
  p->bytes_per_photon = size_t(std::ceil(
      double(PhotonMap::kPayloadBytes) + index_bytes +
      (precompute ? (double(pre_payload) + index_bytes) / double(a.precompute.stride) : 0)));
  Stopwatch load;
  p->scene = load_scene(a.scene.scene, a.scene.options());
  print_warnings(p->scene.warnings);
  check_traceable(p->scene);
  p->embree = std::make_unique<EmbreeScene>(p->scene.mesh);
  p->time_s["load"] = load.seconds();
  if (!max_dist_given) {
    const Mesh& m = p->scene.mesh;
    a.estimate.max_dist = float(0.05 * length(m.bbox_max - m.bbox_min));
  }
  validate(a.estimate);
  return p;
}

void run_photon_stages(Pipeline& p, const PipelineArgs& a, bool precompute) {
  Stopwatch trace;
  p.traced = obtain_photons(p.scene, *p.embree, a.photons, p.bytes_per_photon, &p.trace_params);
  p.time_s["trace"] = trace.seconds();

  Stopwatch partition;
  p.partition = partition_polygons(p.scene.mesh, build_edge_table(p.scene.mesh), a.partition);
  p.time_s["partition"] = partition.seconds();

  Stopwatch balance;
  p.maps = std::make_unique<PhotonMapSet>(p.traced.photons, p.partition.map_of_polygon,
                                          p.partition.maps, a.maps);
  p.time_s["balance"] = balance.seconds();
  p.estimator = std::make_unique<IrradianceEstimator>(*p.maps, a.estimate);

  if (precompute) {
    Stopwatch pre;
    p.precomputed =
        std::make_unique<PrecomputedIrradiance>(*p.estimator, p.scene.mesh, a.precompute);
    p.time_s["precompute"] = pre.seconds();
  }
}

namespace {

Json per_photon(double bytes, size_t photons) {
  return photons ? Json(bytes / double(photons)) : Json(nullptr);
}

}  // namespace

Json pipeline_json(const Pipeline& p, const PipelineArgs& a) {
  const PhotonMapSet& maps = *p.maps;
  Json j;
  j["scene"] = p.scene.source;
  j["mode"] = map_mode_name(a.maps.mode);
  j["index"] = maps.maps() ? maps.map(0).index->spec() : a.maps.index;
  j["alpha"] = a.partition.alpha_deg;
  j["seams"] = a.partition.seams;
  j["maps"] = maps.maps();
  j["partitions"] = p.partition.maps;
  j["emitted"] = p.traced.stats.emitted;
  j["stored"] = p.traced.stats.stored;
  if (a.maps.mode == MapMode::automatic) {
    const AutoChoice& c = maps.auto_choice();
    j["auto"] = {{"chose", c.chose},
                 {"reason", c.reason},
                 {"min_photons", a.maps.min_photons},
                 {"own_maps", c.own_maps},
                 {"shared_partitions", c.shared_partitions},
                 {"shared_photons", c.shared_photons}};
  }
  size_t largest = 0;
  for (size_t m = 0; m < maps.maps(); ++m) largest = std::max(largest, maps.map(m).size());
  j["largest_map_photons"] = largest;
  j["k"] = a.estimate.k;
  j["max_dist"] = a.estimate.max_dist;
  j["area"] = area_method_name(a.estimate.area);
  j["trace"] = trace_json(p.traced.stats);
  const size_t n = maps.photons();
  j["bytes_per_photon"] = {
      {"index", per_photon(double(maps.index_bytes()), n)},
      {"payload", per_photon(double(maps.payload_bytes()), n)},
      {"total", per_photon(double(maps.index_bytes() + maps.payload_bytes()), n)}};
  if (p.precomputed) {
    const PrecomputedIrradiance& pre = *p.precomputed;
    j["precompute"] = {{"stride", a.precompute.stride},
                       {"photons", pre.count()},
                       {"payload_bytes_per_photon",
                        {{"single", PrecomputedIrradiance::payload_bytes(true)},
                         {"topology", PrecomputedIrradiance::payload_bytes(false)}}},
                       {"bytes_per_photon",
                        {{"index", per_photon(double(pre.index_bytes()), pre.count())},
                         {"payload", per_photon(double(pre.payload_bytes()), pre.count())}}}};
  }
  return j;
}

std::string pipeline_summary(const Pipeline& p) {
  std::ostringstream s;
  s << trace_summary(p.traced.stats) << "\n"
    << p.partition.maps << " partitions, " << p.maps->maps() << " photon maps ("
    << map_mode_name(p.maps->mode()) << ")";
  if (p.maps->mode() == MapMode::automatic) s << ": " << p.maps->auto_choice().reason;
  s << "\n";
  return s.str();
}

}  // namespace pmlab::cli
