#include "cli/photon_args.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "base/error.h"
#include "base/memory_budget.h"
#include "cli/integer_option.h"
#include "photon/photon_file.h"
#include "photon/pipeline.h"

namespace pmlab::cli {

namespace {

Json to_json(const Rgb& c) {
  return {c.r, c.g, c.b};
}

Json rate(double count, double seconds) {
  return seconds > 0 ? Json(count / seconds) : Json(nullptr);
}

std::ostream& operator<<(std::ostream& os, MapKind map) {
  return os << map_kind_name(map);
}

// UsageError when a flag given on the command line disagrees with the file.
template <typename T>
void require_same(const CLI::Option* flag, const T& given, const T& in_file,
                  const std::string& file) {
  if (!flag || flag->count() == 0 || given == in_file) return;
  std::ostringstream s;
  s << flag->get_name() << " " << given << " differs from the " << in_file << " that " << file
    << " was traced with (drop " << flag->get_name() << ", or trace again)";
  throw UsageError(s.str());
}

TraceResult read_photons(const Scene& scene, const PhotonArgs& args, size_t bytes_per_photon,
                         TraceParams* params_out) {
  const std::string& path = args.photons_in;
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > kPhotonFileHeaderBytes) {
    const size_t photons = size_t((size - kPhotonFileHeaderBytes) / sizeof(Photon));
    check_memory(saturating_bytes(photons, bytes_per_photon),
                 "--photons-in " + path + " (" + std::to_string(photons) + " photons)",
                 std::to_string(bytes_per_photon) + " B per photon");
  }
  TraceParams file_params;
  TraceResult result = read_photon_file(path, scene.mesh, &file_params);
  const TraceParams& p = args.params;
  require_same(args.photons_flag, p.photons, file_params.photons, path);
  require_same(args.seed_flag, p.seed, file_params.seed, path);
  require_same(args.map_flag, p.map, file_params.map, path);
  require_same(args.max_depth_flag, p.max_depth, file_params.max_depth, path);
  if (params_out) *params_out = file_params;
  return result;
}

}  // namespace

void add_photon_args(CLI::App& cmd, PhotonArgs& args) {
  TraceParams& p = args.params;
  args.photons_flag = add_integer_option(
      cmd, "--photons", p.photons,
      "Photons to store, e.g. 200000 or 2e5 (the tracer emits whole paths until at least this "
      "many are stored)");
  args.seed_flag = add_integer_option(cmd, "--seed", p.seed, "Random seed of the photon paths");
  args.map_flag = cmd.add_option_function<std::string>(
                         "--map", [&p](const std::string& name) { p.map = parse_map_kind(name); },
                         "indirect: photons after at least one diffuse bounce; global: direct "
                         "hits too")
                      ->check(CLI::IsMember({"indirect", "global"}))
                      ->default_str(map_kind_name(p.map));
  args.max_depth_flag =
      add_integer_option(cmd, "--max-depth", p.max_depth, "Diffuse bounces before a path is cut");
  add_integer_option(
      cmd, "--batch", p.batch,
      "Paths per batch of the parallel tracer (speed only: the photons do not change)");
  cmd.add_option("--photons-in", args.photons_in,
                 "Reuse the photons of this file (pmlab trace --out) instead of tracing");
}

TraceResult obtain_photons(const Scene& scene, const EmbreeScene& embree, const PhotonArgs& args,
                           size_t extra_bytes_per_photon, TraceParams* params_out) {
  if (!args.photons_in.empty())
    return read_photons(scene, args, sizeof(Photon) + extra_bytes_per_photon, params_out);

  if (params_out) *params_out = args.params;
  return trace_checked(scene, embree, args.params, extra_bytes_per_photon,
                       "--photons " + std::to_string(args.params.photons));
}

Json trace_json(const TraceStats& s) {
  return {
      {"emitted", s.emitted},
      {"stored", s.stored},
      {"rays", s.rays},
      {"depth_capped", s.depth_capped},
      {"escaped", s.escaped},
      {"photons_per_s", rate(double(s.stored), s.seconds)},
      {"rays_per_s", rate(double(s.rays), s.seconds)},
      {"paths_per_s", rate(double(s.emitted), s.seconds)},
      {"emitted_power", to_json(s.emitted_power)},
      {"stored_power", to_json(s.stored_power)},
  };
}

std::string trace_summary(const TraceStats& s) {
  std::ostringstream o;
  o << s.stored << " photons stored from " << s.emitted << " paths (" << s.rays << " rays, "
    << s.escaped << " escaped, " << s.depth_capped << " cut by --max-depth) in " << s.seconds
    << " s";
  if (s.seconds > 0)
    o << ": " << std::setprecision(3) << double(s.stored) / s.seconds / 1e6 << " M photons/s, "
      << double(s.rays) / s.seconds / 1e6 << " M rays/s" << std::setprecision(6);
  o << "; emitted power (" << s.emitted_power.r << ", " << s.emitted_power.g << ", "
    << s.emitted_power.b << ") W, stored (" << s.stored_power.r << ", " << s.stored_power.g << ", "
    << s.stored_power.b << ") W";
  return o.str();
}

}  // namespace pmlab::cli
