#include "cli/cli_common.h"

#include <algorithm>
#include <iostream>

#include <tbb/info.h>

#include "base/error.h"
#include "base/memory_budget.h"
#include "cli/integer_option.h"

namespace pmlab::cli {

SceneOptions SceneArgs::options() const {
  SceneOptions o;
  o.mesh.weld = weld;
  o.albedo_scale = albedo_scale;
  for (const std::string& e : emitters) o.emitters.push_back(parse_emitter(e));
  return o;
}

void add_scene_args(CLI::App& cmd, SceneArgs& args) {
  cmd.add_option("--scene", args.scene,
                 "A built-in (cornell, room, furnace[:le=1,rho=0.5], terrain[:n=64,rough=0.6]), an "
                 ".obj or a .toml file")
      ->required();
  cmd.add_option("--weld", args.weld,
                 "Merge positions closer than this fraction of the bounding-box diagonal");
  cmd.add_option("--emitter", args.emitters,
                 "MATERIAL=R[,G,B]: polygons of that material emit this radiance (repeatable)");
  cmd.add_option("--albedo-scale", args.albedo_scale, "Scale every albedo by this factor");
}

void add_output_args(CLI::App& cmd, OutputArgs& args) {
  cmd.add_flag("--json", args.json, "Print one JSON object on stdout; text goes to stderr");
  add_integer_option(cmd, "--threads", args.threads, "Worker threads (0: all cores)", 0,
                     kMaxThreads);
  add_max_memory_arg(cmd);
}

void add_max_memory_arg(CLI::App& cmd) {
  const CLI::Validator size(
      [](std::string& text) {
        return parse_memory_size(text)
                   ? std::string()
                   : "'" + text + "' is not a size: expected " + kMemorySizeSyntax;
      },
      "");
  cmd.add_option_function<std::string>(
         "--max-memory", [](const std::string& text) { set_max_memory(text); },
         std::string("Refuse work whose memory estimate exceeds SIZE (") + kMemorySizeSyntax +
             "); default PMLAB_MAX_MEMORY, else the available memory less max(10 %, 512 MiB)")
      ->check(size)
      ->type_name("SIZE");
  // A bad PMLAB_MAX_MEMORY is refused before any work, as a bad flag is.
  cmd.parse_complete_callback([] { check_max_memory_env(); });
}

ThreadLimit::ThreadLimit(int threads) {
  if (threads > 0)
    control_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                     size_t(threads));
}

int ThreadLimit::threads() const {
  return int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << w << "\n";
}

void print_json(const Json& j) {
  std::cout << j.dump(2) << std::endl;
}

std::string flag_name(const std::string& param) {
  std::string flag = "--" + param;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

}  // namespace pmlab::cli
