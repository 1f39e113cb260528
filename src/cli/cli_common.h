// What every pmlab subcommand shares: the scene options, --json and
// --threads, the JSON envelope, and warnings on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "base/comm.h"
#include "base/output_path.h"
#include "scene/scene.h"

namespace pmlab::cli {

struct SceneArgs {
  std::string scene;
  double weld = MeshOptions{}.weld;
  std::vector<std::string> emitters;
  float albedo_scale = SceneOptions{}.albedo_scale;

  SceneOptions options() const;
};
// --scene (required unless `required` is false: pmlab knn needs it only for
// photons: and surface: sources), --weld, --emitter, --albedo-scale.
void add_scene_args(CLI::App& cmd, SceneArgs& args, bool required = true);

// The files a --scene value reads, for check_outputs_are_not_inputs
// (base/output_path.h): the .obj or .toml it names and the mesh.path files of
// a TOML scene. Not yet the .mtl files an OBJ names (they would have to be
// read out of the OBJ first; the OBJ loader could list them).
std::vector<NamedPath> scene_inputs(const SceneArgs& args);

struct OutputArgs {
  bool json = false;
  int threads = 0;  // 0: all cores
};
// --json, --threads and --max-memory.
void add_output_args(CLI::App& cmd, OutputArgs& args);
// --distributed: under an MPI launcher, the command's work is divided among
// the ranks (without one it runs the same code at one rank). Shared by trace,
// irradiance and render.
void add_distributed_flag(CLI::App& cmd, bool& distributed);

// --max-memory SIZE (base/memory_budget.h), which sets the process's memory
// budget; a bad PMLAB_MAX_MEMORY exits 2 once the command line is parsed.
void add_max_memory_arg(CLI::App& cmd);

// Limits TBB to --threads for as long as it lives; threads() is the count in force.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  int threads() const;

 private:
  std::unique_ptr<tbb::global_control> control_;
};

// Warnings go to stderr, always (stdout may hold the JSON).
// The flag that sets a library parameter: "max_dist" -> "--max-dist" (a
// ParamError names the parameter; the CLI names the flag).
std::string flag_name(const std::string& param);

// One line each, on rank 0 only: every rank reads the same inputs and would
// repeat them.
void print_warnings(const std::vector<std::string>& warnings);

// One JSON object on stdout, flushed and checked (check_stdout).
using Json = nlohmann::ordered_json;  // keys in the order written

// Collective: every rank's report of a distributed run for the JSON's
// per_rank, in rank order on rank 0 (null elsewhere): rank, host, bytes sent
// and received so far, peak resident memory (null when unknown), then `mine`.
Json gather_rank_reports(Comm& comm, const Json& mine);
void print_json(const Json& j);

// Flushes stdout; InputError "error writing to standard output: <reason>"
// when any write to it failed (a full disk, /dev/full, a closed descriptor),
// so that a cut output never ends with exit 0. main() calls it last.
// earlier_errno: the errno of the writes just made, when the caller has it
// (the reason given when the failure left none).
void check_stdout(int earlier_errno = 0);

// Subcommands.
void add_scene_command(CLI::App& app);
void add_knn_command(CLI::App& app);
void add_trace_command(CLI::App& app);
void add_partition_command(CLI::App& app);
void add_irradiance_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_reference_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_samples_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_stats_command(CLI::App& app);

}  // namespace pmlab::cli
