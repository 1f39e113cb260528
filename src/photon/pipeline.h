// The photon pipeline, assembled in one place: scene -> photons -> partition
// -> maps -> estimator (-> precomputation). The CLI's photon commands, the
// scene sweep and pmlab-pipeline-bench run these stages; each stage's
// parameters are its own struct, gathered in PipelineParams, and the
// defaults and memory checks that span stages live here.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "base/comm.h"
#include "photon/distributed_trace.h"
#include "photon/irradiance.h"
#include "photon/map_merge.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "photon/photon_tracer.h"
#include "photon/precompute.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab {

struct PipelineParams {
  std::string scene = "cornell";  // a built-in name, a scene file or an OBJ (load_scene)
  SceneOptions scene_options;
  TraceParams trace;
  PartitionParams partition;
  MapSetParams maps;
  // estimate.max_dist 0 stands for the default, kDefaultMaxDistFraction of
  // the scene's bounding-box diagonal (resolve_max_dist).
  EstimateParams estimate;
  bool precompute = false;
  PrecomputeParams precomputation;
};

// The default search radius, as a fraction of the scene's bounding-box diagonal.
constexpr double kDefaultMaxDistFraction = 0.05;
// estimate.max_dist, or the default for this mesh when it is 0.
float resolve_max_dist(const EstimateParams& estimate, const Mesh& mesh);

// Bytes a point of this back end's index takes, measured on a build of 4096
// random points (back ends differ by an order of magnitude: 0 for brute, over
// 100 for embree and FLANN's forests). ParamError "index" for a bad spec.
double index_bytes_per_point(const std::string& index_spec);

// Bytes per stored photon that the maps, their index and (with precompute)
// the precomputation add to the tracer's photon record.
size_t maps_bytes_per_photon(const PipelineParams& params);

// Refuses (InputError, with the estimate) when tracing `trace.photons` (a
// path may store max_depth + 1 beyond them) at sizeof(Photon) +
// extra_bytes_per_photon each exceeds the memory budget. `what` names the
// request the way the front end's user wrote it ("--photons 2e9"); when the
// depth drives the estimate (max_depth + 1 > photons) the message names
// depth_what instead ("max_depth = 1e9"; "" for "--max-depth N"). The
// tracer's batches in flight are checked next, named by batch_what
// ("batch = 1e9"; "" for "--batch N").
void check_photon_memory(const TraceParams& trace, size_t extra_bytes_per_photon,
                         const std::string& what, const std::string& depth_what = "",
                         const std::string& batch_what = "");

// Checks every parameter that needs no scene (ParamError naming it), the
// index spec included, before any work. max_dist 0 passes (the default).
void validate(const PipelineParams& params);

// Wall seconds per stage, in the order the stages first ran (reports list
// them so).
struct StageSeconds {
  std::vector<std::pair<std::string, double>> stages;
  double& operator[](const std::string& stage) {
    for (auto& [name, s] : stages)
      if (name == stage) return s;
    return stages.emplace_back(stage, 0.0).second;
  }
};

// The maps' figures the reports show, the whole run's (a distributed run's
// ranks sum theirs, map_figures_stage).
struct MapFigures {
  std::string index_spec;  // the maps' back end, as it names itself
  uint64_t photons = 0, largest_map = 0, index_bytes = 0, payload_bytes = 0;
  uint64_t precomputed = 0, precomputed_index_bytes = 0, precomputed_payload_bytes = 0;
};

// What one rank of a distributed run did, for the JSON's per_rank.
struct RankRecord {
  uint64_t photons_traced = 0;    // stored by this rank's tracing
  uint64_t photons_received = 0;  // from other ranks, for the maps it owns
  uint64_t maps_owned = 0, photons_owned = 0;
  uint64_t map_bytes = 0;  // index + payload (+ precomputation) of its maps
  double trace = 0, exchange = 0, balance = 0, precompute = 0, estimate = 0;  // seconds
};

// A distributed run (issue 18): maps owned by ranks (photon/map_assignment.h).
struct DistributedRun {
  Comm* comm = nullptr;
  std::vector<int> owner;  // per map
  RankRecord mine;
};

// The state of one run of the pipeline, filled stage by stage.
struct Pipeline {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  TraceParams trace_params;  // in force (a photon file's own, when read from one)
  TraceResult traced;
  Partition partition;
  std::optional<MergeRecord> merge;  // merged mode: what the merging did
  std::unique_ptr<PhotonMapSet> maps;
  std::unique_ptr<MapSurfaces> surfaces;  // with the surface area only
  std::unique_ptr<IrradianceEstimator> estimator;
  std::unique_ptr<PrecomputedIrradiance> precomputed;
  // load, trace, partition, merge (merged mode), exchange (distributed), balance, precompute
  StageSeconds seconds;
  size_t bytes_per_photon = 0;  // maps_bytes_per_photon of the parameters
  MapFigures figures;           // set by map_stages and distributed_map_stages
  std::optional<DistributedRun> distributed;
};

// Validates, loads the scene (its warnings in scene.warnings), checks it is
// traceable (InputError), builds its BVH, and resolves params.estimate's
// max_dist. The photons come next: trace_stage, or a front end's own (a
// photon file) into traced and trace_params.
std::unique_ptr<Pipeline> load_stage(PipelineParams& params);

// Validates the parameters (ParamError), checks the scene is traceable
// (InputError), refuses what cannot fit (check_photon_memory) and traces.
TraceResult trace_checked(const Scene& scene, const EmbreeScene& embree, const TraceParams& trace,
                          size_t extra_bytes_per_photon, const std::string& what,
                          const std::string& depth_what = "", const std::string& batch_what = "");

// trace_checked with params.trace into p.traced and p.trace_params.
void trace_stage(Pipeline& p, const PipelineParams& params, const std::string& what);

// The partition of a mesh by the crease rule (edge table included).
Partition partition_stage(const Mesh& mesh, const PartitionParams& params);

// merged mode's merging of `partition` (map_merge.h) for these photons, at
// ceil(params.maps.merge_below * params.estimate.k) photons, creases
// unoriented as the partition's. InputError for photons of another scene.
MergedPartition merge_stage(const Mesh& mesh, const EdgeTable& edges, const Partition& partition,
                            const std::vector<Photon>& photons, const PipelineParams& params);

// Partition, (merged mode) merge, maps, estimator and, when
// params.precompute, the precomputation.
void map_stages(Pipeline& p, const PipelineParams& params);

// trace_checked's checks for a distributed run (memory for this rank's
// share, ceil(photons / N)), then trace_photons_distributed.
TracedShare trace_distributed_checked(Comm& comm, const Scene& scene, const EmbreeScene& embree,
                                      const TraceParams& trace, size_t extra_bytes_per_photon,
                                      const std::string& what);

// map_stages for one rank of a distributed run (collective; docs/pipeline.md,
// "Distributed maps"): every rank partitions (and merges) alike from the
// photon counts per partition summed over the ranks, the maps are assigned
// to ranks (assign_maps), each photon of `share` goes to its map's owner
// (exchange_photons) and each rank fills, balances and precomputes the maps
// it owns, each as in one process. p.distributed records it; p.traced keeps
// the run's stats and no photons. UsageError for single maps at N > 1.
void distributed_map_stages(Comm& comm, Pipeline& p, const PipelineParams& params,
                            TracedShare share);

}  // namespace pmlab
