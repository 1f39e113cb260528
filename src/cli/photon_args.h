// What every command that needs photons shares (trace, partition,
// irradiance, render): the tracer flags, --photons-in, getting the photons
// (read or traced, within the memory budget), and reporting the trace.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "cli/cli_common.h"
#include "photon/photon_tracer.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

namespace pmlab::cli {

struct PhotonArgs {
  TraceParams params;
  std::string photons_in;  // --photons-in F: reuse a photon file instead of tracing
  // Set by add_photon_args, to tell flags given on the command line from defaults.
  const CLI::Option* photons_flag = nullptr;
  const CLI::Option* seed_flag = nullptr;
  const CLI::Option* map_flag = nullptr;
  const CLI::Option* max_depth_flag = nullptr;
};

// Adds --photons, --seed, --map, --max-depth, --batch and --photons-in.
void add_photon_args(CLI::App& cmd, PhotonArgs& args);

// With --photons-in: reads the file (InputError for a bad file); --photons,
// --seed, --map or --max-depth given on the command line must equal the
// file's, else UsageError naming the flag. Otherwise trace_checked
// (src/photon/pipeline.h): validated, traceable, within memory at
// sizeof(Photon) + extra_bytes_per_photon a photon. extra_bytes_per_photon: what the command adds
// per photon (index, precomputed irradiance...). params_out (optional) receives the parameters in
// force: the file's with --photons-in, else args.params.
TraceResult obtain_photons(const Scene& scene, const EmbreeScene& embree, const PhotonArgs& args,
                           size_t extra_bytes_per_photon, TraceParams* params_out = nullptr);

// The trace figures every command reports the same way: emitted, stored,
// rays, depth_capped, escaped, photons_per_s, rays_per_s, paths_per_s,
// emitted_power, stored_power (rates null when the time is 0).
Json trace_json(const TraceStats& stats);

// One human-readable line of the same figures.
std::string trace_summary(const TraceStats& stats);

}  // namespace pmlab::cli
