// The stages the photon-map commands share (irradiance, render), with their
// flags: scene -> photons -> partition -> maps -> estimator -> precompute.
// Each stage's parameters are its struct's fields, named as the flags.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "cli/cli_common.h"
#include "scene/embree_scene.h"
#include "photon/irradiance.h"
#include "photon/partition.h"
#include "cli/photon_args.h"
#include "photon/photon_map_set.h"
#include "photon/precompute.h"
#include "scene/scene.h"

namespace pmlab::cli {

struct PipelineArgs {
  SceneArgs scene;
  PhotonArgs photons;
  PartitionParams partition;
  MapSetParams maps;
  std::string mode = "topology";  // --maps
  EstimateParams estimate;
  std::string area = "disc";  // --area
  const CLI::Option* max_dist_flag = nullptr;
  PrecomputeParams precompute;
};

// The partitioner's flags (pmlab partition has them too).
void add_partition_args(CLI::App& cmd, PartitionParams& params);

// Adds the flags of every stage, defaults shown by --help.
void add_pipeline_args(CLI::App& cmd, PipelineArgs& args);

struct Pipeline {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  TraceParams trace_params;  // in force (the file's with --photons-in)
  TraceResult traced;
  Partition partition;
  std::unique_ptr<PhotonMapSet> maps;
  std::unique_ptr<IrradianceEstimator> estimator;
  std::unique_ptr<PrecomputedIrradiance> precomputed;
  Json time_s = Json::object();  // load, trace, partition, balance, precompute
  // What the maps, their index and the precomputation take per photon beyond
  // the photon record, for the up-front memory refusal (load_stage).
  size_t bytes_per_photon = 0;
};

// Checks every flag that needs no scene (UsageError), loads the scene and its
// BVH. The rest waits for run_photon_stages, so that a command can check its
// own input (query files) against the scene before the long work.
std::unique_ptr<Pipeline> load_stage(PipelineArgs& args, bool precompute);

// Photons, partition, maps, estimator and, when asked, the precomputation.
void run_photon_stages(Pipeline& p, const PipelineArgs& args, bool precompute);

// The figures every photon-map command reports: maps, partitions, emitted,
// stored, auto (for --maps auto), trace, memory, precompute.
Json pipeline_json(const Pipeline& p, const PipelineArgs& args);

// One human-readable paragraph of the same.
std::string pipeline_summary(const Pipeline& p);

}  // namespace pmlab::cli
