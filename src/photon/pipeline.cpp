#include "photon/pipeline.h"

#include <cmath>

#include "base/error.h"
#include "base/memory_budget.h"
#include "base/points_csv.h"
#include "base/stopwatch.h"
#include "indexes/registry.h"
#include "photon/map_assignment.h"
#include "photon/photon_exchange.h"
#include "scene/edge_table.h"

namespace pmlab {

float resolve_max_dist(const EstimateParams& estimate, const Mesh& mesh) {
  if (estimate.max_dist != 0) return estimate.max_dist;
  return float(kDefaultMaxDistFraction * length(mesh.bbox_max - mesh.bbox_min));
}

double index_bytes_per_point(const std::string& index_spec) {
  std::unique_ptr<PointIndex> index = make_index(index_spec);
  const std::vector<Vec3f> sample = random_points(4096, 1);
  index->build(sample.data(), sample.size());
  return double(index->memory_bytes()) / double(sample.size());
}

size_t maps_bytes_per_photon(const PipelineParams& params) {
  const double index_bytes = index_bytes_per_point(params.maps.index);
  // The map's payload and index, and a stride-th of a precomputed photon and
  // its index: with the normal unless no map can be shared (topology; merged
  // maps may be).
  const size_t pre_payload =
      PrecomputedIrradiance::payload_bytes(params.maps.mode != MapMode::topology);
  return size_t(std::ceil(double(PhotonMap::kPayloadBytes) + index_bytes +
                          (params.precompute ? (double(pre_payload) + index_bytes) /
                                                   double(params.precomputation.stride)
                                             : 0)));
}

void check_photon_memory(const TraceParams& trace, size_t extra_bytes_per_photon,
                         const std::string& what, const std::string& depth_what,
                         const std::string& batch_what) {
  const size_t record = sizeof(Photon);
  const size_t per_photon = saturating_add(record, extra_bytes_per_photon);
  // A path stores at most max_depth + 1 photons beyond the last needed (a
  // scene of albedo 1 reaches that), so the depth may drive the estimate.
  const size_t path = size_t(trace.max_depth) + 1;
  const size_t most = saturating_add(trace.photons, path);
  const bool by_depth = path > trace.photons;
  std::string detail = std::to_string(record) + " B per photon" +
                       (extra_bytes_per_photon
                            ? " + " + std::to_string(extra_bytes_per_photon) + " B for the command"
                            : "");
  if (saturating_bytes(most, per_photon) == SIZE_MAX)
    detail =
        std::to_string(most) + " photons x " + std::to_string(per_photon) + " B overflows 64 bits";
  else if (by_depth)
    detail = "a path may store up to " + std::to_string(path) + " photons beyond the " +
             std::to_string(trace.photons) + " asked for, at " + detail;
  check_memory(saturating_bytes(most, per_photon),
               by_depth ? (depth_what.empty() ? "--max-depth " + std::to_string(trace.max_depth)
                                              : depth_what)
                        : what,
               detail);
  // Then the tracer's batches in flight (a few per thread that runs), which --batch drives.
  const size_t photons = saturating_bytes(most, per_photon), buffers = trace_buffer_bytes(trace);
  check_memory(saturating_add(photons, buffers),
               batch_what.empty() ? "--batch " + std::to_string(trace.batch) : batch_what,
               std::to_string(trace_batches_in_flight()) + " batches in flight at " +
                   format_bytes(double(buffers / trace_batches_in_flight())) + ", besides " +
                   format_bytes(double(photons)) + " of photons");
}

void validate(const PipelineParams& params) {
  check_partition_params(params.partition);
  check_map_set_params(params.maps);
  validate(params.precomputation);
  EstimateParams estimate = params.estimate;
  if (estimate.max_dist == 0) estimate.max_dist = 1;  // the default, resolved with the scene
  validate(estimate);
}

std::unique_ptr<Pipeline> load_stage(PipelineParams& params) {
  validate(params);
  auto p = std::make_unique<Pipeline>();
  p->bytes_per_photon = maps_bytes_per_photon(params);  // and a bad index spec fails now
  Stopwatch load;
  p->scene = load_scene(params.scene, params.scene_options);
  check_traceable(p->scene);
  p->embree = std::make_unique<EmbreeScene>(p->scene.mesh);
  p->seconds["load"] = load.seconds();
  params.estimate.max_dist = resolve_max_dist(params.estimate, p->scene.mesh);
  validate(params.estimate);
  return p;
}

TraceResult trace_checked(const Scene& scene, const EmbreeScene& embree, const TraceParams& trace,
                          size_t extra_bytes_per_photon, const std::string& what,
                          const std::string& depth_what, const std::string& batch_what) {
  validate(trace);
  check_traceable(scene);
  check_photon_memory(trace, extra_bytes_per_photon, what, depth_what, batch_what);
  return trace_photons(scene.mesh, embree, trace);
}

void trace_stage(Pipeline& p, const PipelineParams& params, const std::string& what) {
  Stopwatch trace;
  p.traced = trace_checked(p.scene, *p.embree, params.trace, p.bytes_per_photon, what);
  p.trace_params = params.trace;
  p.seconds["trace"] = trace.seconds();
}

Partition partition_stage(const Mesh& mesh, const PartitionParams& params) {
  return partition_polygons(mesh, build_edge_table(mesh), params);
}

MergedPartition merge_stage(const Mesh& mesh, const EdgeTable& edges, const Partition& partition,
                            const std::vector<Photon>& photons, const PipelineParams& params) {
  return merge_small_maps(mesh, edges, partition, photons_per_map(partition, photons),
                          merge_threshold(params.maps.merge_below, params.estimate.k),
                          params.partition.unoriented);
}

namespace {

// The area's surfaces, the estimator and, when asked, the precomputation
// over p.maps (the maps this rank filled).
void estimator_stages(Pipeline& p, const PipelineParams& params) {
  if (params.estimate.area == AreaMethod::surface)
    p.surfaces = std::make_unique<MapSurfaces>(p.scene.mesh, *p.embree, *p.maps);
  p.estimator = std::make_unique<IrradianceEstimator>(*p.maps, params.estimate, p.surfaces.get());

  if (params.precompute) {
    Stopwatch pre;
    p.precomputed =
        std::make_unique<PrecomputedIrradiance>(*p.estimator, p.scene.mesh, params.precomputation);
    p.seconds["precompute"] = pre.seconds();
  }
}

// The figures of the maps this process holds (index_spec and largest_map
// from the layout: every rank has it).
MapFigures local_figures(const Pipeline& p, const PipelineParams& params) {
  MapFigures f;
  const PhotonMapSet& maps = *p.maps;
  // As the back end names itself (a rank may own no map 0 and build it).
  f.index_spec = maps.maps() == 0    ? params.maps.index
                 : maps.map(0).index ? maps.map(0).index->spec()
                                     : make_index(params.maps.index)->spec();
  for (uint64_t n : maps.planned_photons()) f.largest_map = std::max(f.largest_map, n);
  f.photons = maps.photons();
  f.index_bytes = maps.index_bytes();
  f.payload_bytes = maps.payload_bytes();
  if (p.precomputed) {
    f.precomputed = p.precomputed->count();
    f.precomputed_index_bytes = p.precomputed->index_bytes();
    f.precomputed_payload_bytes = p.precomputed->payload_bytes();
  }
  return f;
}

}  // namespace

void map_stages(Pipeline& p, const PipelineParams& params) {
  Stopwatch partition;
  const EdgeTable edges = build_edge_table(p.scene.mesh);
  p.partition = partition_polygons(p.scene.mesh, edges, params.partition);
  p.seconds["partition"] = partition.seconds();

  MergedPartition merged;
  const bool merging = params.maps.mode == MapMode::merged;
  if (merging) {
    Stopwatch merge;
    merged = merge_stage(p.scene.mesh, edges, p.partition, p.traced.photons, params);
    p.merge = merged.record;
    p.seconds["merge"] = merge.seconds();
  }

  Stopwatch balance;
  p.maps = merging ? std::make_unique<PhotonMapSet>(p.traced.photons, merged.partition_of_polygon,
                                                    merged.partitions, params.maps, merged.merged)
                   : std::make_unique<PhotonMapSet>(p.traced.photons, p.partition.map_of_polygon,
                                                    p.partition.maps, params.maps);
  p.seconds["balance"] = balance.seconds();
  estimator_stages(p, params);
  p.figures = local_figures(p, params);
}

TracedShare trace_distributed_checked(Comm& comm, const Scene& scene, const EmbreeScene& embree,
                                      const TraceParams& trace, size_t extra_bytes_per_photon,
                                      const std::string& what) {
  validate(trace);
  check_traceable(scene);
  TraceParams share = trace;
  share.photons = (trace.photons + size_t(comm.size()) - 1) / size_t(comm.size());
  check_photon_memory(share, extra_bytes_per_photon,
                      what + " (" + std::to_string(share.photons) + " on each of " +
                          std::to_string(comm.size()) + " ranks)");
  return trace_photons_distributed(comm, scene.mesh, embree, trace);
}

void distributed_map_stages(Comm& comm, Pipeline& p, const PipelineParams& params,
                            TracedShare share) {
  if (params.maps.mode == MapMode::single && comm.size() > 1)
    throw UsageError(
        "--maps single cannot be distributed: one map cannot be split by partition "
        "(use --maps topology, auto or merged; docs/pipeline.md, \"Distributed maps\")");
  DistributedRun run;
  run.comm = &comm;
  run.mine.photons_traced = share.photons.size();
  p.traced.photons.clear();
  p.traced.stats = share.stats;

  Stopwatch partition;
  const EdgeTable edges = build_edge_table(p.scene.mesh);
  p.partition = partition_polygons(p.scene.mesh, edges, params.partition);
  // The whole run's photons per partition: what one process counts.
  std::vector<uint64_t> count = all_sum(
      comm,
      PhotonMapSet::count_photons(share.photons, p.partition.map_of_polygon, p.partition.maps));
  p.seconds["partition"] = partition.seconds();

  const std::vector<int32_t>* partition_of_polygon = &p.partition.map_of_polygon;
  MergedPartition merged;
  if (params.maps.mode == MapMode::merged) {
    Stopwatch merge;
    merged = merge_small_maps(p.scene.mesh, edges, p.partition, count,
                              merge_threshold(params.maps.merge_below, params.estimate.k),
                              params.partition.unoriented);
    p.merge = merged.record;
    partition_of_polygon = &merged.partition_of_polygon;
    count = merged.photons;
    p.seconds["merge"] = merge.seconds();
  }
  p.maps = std::make_unique<PhotonMapSet>(count, *partition_of_polygon, params.maps, merged.merged);
  run.owner = assign_maps(p.maps->planned_photons(), comm.size());

  Stopwatch exchange;
  // (share's memory goes back once sent, before the maps fill.)
  OwnedPhotons owned =
      exchange_photons(comm, std::move(share), p.maps->map_of_polygon(), run.owner);
  run.mine.exchange = p.seconds["exchange"] = exchange.seconds();
  run.mine.photons_received = owned.received;

  Stopwatch balance;
  std::vector<uint8_t> mine(p.maps->maps(), 0);
  for (size_t m = 0; m < mine.size(); ++m)
    if (run.owner[m] == comm.rank()) mine[m] = 1, ++run.mine.maps_owned;
  p.maps->fill(owned.photons, owned.tracer_index, mine);
  owned = OwnedPhotons();
  run.mine.balance = p.seconds["balance"] = balance.seconds();
  estimator_stages(p, params);
  run.mine.precompute = params.precompute ? p.seconds["precompute"] : 0;

  // The run's figures: this rank's, summed over the ranks.
  const MapFigures f = local_figures(p, params);
  run.mine.photons_owned = f.photons;
  run.mine.map_bytes =
      f.index_bytes + f.payload_bytes + f.precomputed_index_bytes + f.precomputed_payload_bytes;
  const std::vector<uint64_t> sum =
      all_sum(comm, std::vector<uint64_t>{f.photons, f.index_bytes, f.payload_bytes, f.precomputed,
                                          f.precomputed_index_bytes, f.precomputed_payload_bytes});
  p.figures = f;
  p.figures.photons = sum[0], p.figures.index_bytes = sum[1], p.figures.payload_bytes = sum[2];
  p.figures.precomputed = sum[3], p.figures.precomputed_index_bytes = sum[4];
  p.figures.precomputed_payload_bytes = sum[5];
  p.distributed = std::move(run);
}

}  // namespace pmlab
