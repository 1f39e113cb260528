// The flags of the photon pipeline (src/photon/pipeline.h) that the
// photon-map commands share (irradiance, render): each stage's parameters
// are its struct's fields, named as the flags.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "cli/cli_common.h"
#include "cli/photon_args.h"
#include "photon/pipeline.h"

namespace pmlab::cli {

struct PipelineArgs {
  // What the flags set; params.scene, scene_options and trace are taken from
  // `scene` and `photons` by load_stage, params.precompute is the command's.
  PipelineParams params;
  SceneArgs scene;
  PhotonArgs photons;
  std::string mode = "topology";  // --maps
  std::string area = "disc";      // --area
  const CLI::Option* max_dist_flag = nullptr;
  bool distributed = false;  // --distributed (photon/pipeline.h, distributed_map_stages)
};

// The partitioner's flags (pmlab partition has them too).
void add_partition_args(CLI::App& cmd, PartitionParams& params);

// Adds the flags of every stage, defaults shown by --help.
void add_pipeline_args(CLI::App& cmd, PipelineArgs& args);

// Checks every flag that needs no scene (UsageError), loads the scene and its
// BVH (pmlab::load_stage), printing its warnings. The rest waits for
// run_photon_stages, so that a command can check its own input (query files)
// against the scene before the long work.
std::unique_ptr<Pipeline> load_stage(PipelineArgs& args);

// Photons (read with --photons-in, else traced), partition, maps, estimator
// and, with args.params.precompute, the precomputation. With --distributed,
// on every rank of world() (trace_distributed_checked, or a --photons-in
// file's share, then distributed_map_stages).
void run_photon_stages(Pipeline& p, const PipelineArgs& args);

// UsageError unless the ranks can run this: under a launcher with N > 1
// without --distributed, or --maps single at N > 1. load_stage calls it.
void check_distribution(const PipelineArgs& args);

// The JSON's "distributed" object of a distributed run (collective: every
// rank calls it, after p.distributed->mine.estimate is set): every rank's
// record, host, bytes sent and received and peak resident memory, the
// photons owned max / mean and the largest rank's peak. Null on ranks but 0.
Json distributed_json(const Pipeline& p);

// The figures every photon-map command reports: maps, partitions, emitted,
// stored, auto (for --maps auto), trace, memory, precompute.
Json pipeline_json(const Pipeline& p, const PipelineArgs& args);

// The stages' seconds as a JSON object, in the order they ran.
Json stage_seconds_json(const StageSeconds& seconds);

// One human-readable paragraph of the same.
std::string pipeline_summary(const Pipeline& p);

}  // namespace pmlab::cli
