#include "cli/cli_common.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include <tbb/info.h>

#include "base/error.h"
#include "base/memory_budget.h"
#include "base/resident_memory.h"
#include "cli/integer_option.h"
#include "scene/obj_loader.h"

namespace pmlab::cli {

SceneOptions SceneArgs::options() const {
  SceneOptions o;
  o.mesh.weld = weld;
  o.albedo_scale = albedo_scale;
  for (const std::string& e : emitters) o.emitters.push_back(parse_emitter(e));
  return o;
}

void add_scene_args(CLI::App& cmd, SceneArgs& args, bool required) {
  CLI::Option* scene = cmd.add_option(
      "--scene", args.scene,
      "A built-in (cornell, room, furnace[:le=1,rho=0.5], terrain[:n=64,rough=0.6]), "
      "an .obj or a .toml file");
  if (required) scene->required();
  cmd.add_option("--weld", args.weld,
                 "Merge positions closer than this fraction of the bounding-box diagonal");
  cmd.add_option("--emitter", args.emitters,
                 "MATERIAL=R[,G,B]: polygons of that material emit this radiance (repeatable)");
  cmd.add_option("--albedo-scale", args.albedo_scale, "Scale every albedo by this factor");
}

namespace {

bool has_extension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  return std::equal(ext.rbegin(), ext.rend(), path.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

}  // namespace

std::vector<NamedPath> scene_inputs(const SceneArgs& args) {
  std::vector<NamedPath> inputs;
  const std::string& scene = args.scene;
  if (!has_extension(scene, ".obj") && !has_extension(scene, ".toml")) return inputs;  // built-in
  inputs.push_back({"--scene", scene});
  // An OBJ's material libraries are inputs too.
  auto add_libraries = [&](const std::string& obj, const std::string& by) {
    for (const std::string& mtl : obj_material_libraries(obj))
      inputs.push_back({"mtllib of " + by, mtl});
  };
  std::error_code ec;
  if (has_extension(scene, ".obj")) add_libraries(scene, "--scene " + scene);
  if (!has_extension(scene, ".toml") || !std::filesystem::is_regular_file(scene, ec))
    return inputs;  // (a FIFO is read once, by the loader)
  // The mesh files, as scene_file.cpp finds them (relative to the scene file).
  // A file that does not parse names none: loading it reports why, later.
  try {
    const toml::table root = toml::parse_file(scene);
    if (const toml::array* meshes = root["mesh"].as_array())
      for (const toml::node& m : *meshes)
        if (const auto* t = m.as_table())
          if (std::optional<std::string> path = (*t)["path"].value<std::string>()) {
            std::filesystem::path p = *path;
            if (p.is_relative()) p = std::filesystem::path(scene).parent_path() / p;
            inputs.push_back({"mesh.path of --scene " + scene, p.string()});
            if (has_extension(p.string(), ".obj")) add_libraries(p.string(), p.string());
          }
  } catch (const std::exception&) {
  }
  return inputs;
}

void add_output_args(CLI::App& cmd, OutputArgs& args) {
  cmd.add_flag("--json", args.json, "Print one JSON object on stdout; text goes to stderr");
  add_integer_option(cmd, "--threads", args.threads, "Worker threads (0: all cores)", 0,
                     kMaxThreads);
  add_max_memory_arg(cmd);
}

void add_distributed_flag(CLI::App& cmd, bool& distributed) {
  cmd.add_flag("--distributed", distributed,
               "Divide the work among the ranks of an MPI launcher (mpirun, srun); without one, "
               "the same code at one rank");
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
  if (world().rank() != 0) return;  // every rank read the same inputs
  for (const std::string& w : warnings) print_whole(w + "\n");
}

void print_json(const Json& j) {
  errno = 0;
  std::cout << j.dump(2) << "\n";
  check_stdout(errno);
}

void check_stdout(int earlier_errno) {
  // A failed write sets errno once; flushing again may then succeed (stdio
  // drops what it could not write), so each step's errno is kept.
  errno = 0;
  std::cout.flush();
  int err = errno;
  const bool flushed = std::fflush(stdout) == 0;
  if (err == 0) err = errno;
  if (flushed && !std::ferror(stdout) && std::cout) return;
  if (err == 0) err = earlier_errno != 0 ? earlier_errno : EIO;
  std::clearerr(stdout);
  std::cout.clear();
  throw InputError(std::string("error writing to standard output: ") + std::strerror(err));
}

std::string flag_name(const std::string& param) {
  std::string flag = "--" + param;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

Json gather_rank_reports(Comm& comm, const Json& mine) {
  Json j = {{"rank", comm.rank()},
            {"host", comm.host()},
            {"bytes_sent", comm.bytes_sent()},
            {"bytes_received", comm.bytes_received()}};
  const std::optional<size_t> peak = peak_resident_bytes();
  j["peak_rss_bytes"] = peak ? Json(*peak) : Json(nullptr);
  j.update(mine);
  const std::string text = j.dump();  // doubles round-trip exactly
  const std::vector<Bytes> got = comm.gather(Bytes(text.begin(), text.end()), 0);
  if (comm.rank() != 0) return nullptr;
  Json all = Json::array();
  for (const Bytes& b : got) all.push_back(Json::parse(b.begin(), b.end()));
  return all;
}

}  // namespace pmlab::cli
