// pmlab samples: a sample set of surface query points (src/sample_set.h),
// stratified by area plus a share near the crease and boundary edges at
// --alpha, each tagged with its region: the query file of `pmlab irradiance
// --queries` and `pmlab reference --queries`, scored by `pmlab compare`.
#include <iostream>

#include "accuracy/sample_set.h"
#include "base/atomic_file.h"
#include "base/error.h"
#include "base/memory_budget.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/integer_option.h"
#include "cli/pipeline.h"

namespace pmlab::cli {

namespace {

struct SamplesArgs {
  SampleSetParams params;
  std::string out;
};

Json sample_set_json(const SampleSetParams& p, const SampleSet& s) {
  Json j;
  j["n"] = s.points.size();
  j["area_points"] = s.area_points;
  j["edge_points"] = s.edge_points;
  j["edge_fraction"] = p.edge_fraction;
  j["edge_dist"] = p.edge_dist;
  j["alpha"] = p.partition.alpha_deg;
  j["seams"] = p.partition.seams;
  j["unoriented"] = p.partition.unoriented;
  j["seed"] = p.seed;
  Json regions;
  for (size_t r = 0; r < kRegions; ++r) regions[region_name(Region(r))] = s.region_points[r];
  j["regions"] = regions;
  j["edges"] = {
      {"connected", s.connected_edges}, {"crease", s.crease_edges}, {"boundary", s.boundary_edges}};
  j["area"] = s.area;
  j["edge_length"] = s.edge_length;
  j["warnings"] = s.warnings;
  return j;
}

void run(const SceneArgs& scene_args, SamplesArgs& a, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  check_sample_set_params(a.params);  // before any work or file
  // A point, its position and its region while the regions are classified.
  const size_t per_point = sizeof(SamplePoint) + sizeof(Vec3f) + sizeof(Region);
  check_memory(saturating_bytes(a.params.n, per_point), "--n " + std::to_string(a.params.n),
               std::to_string(per_point) + " B per point");
  check_outputs_are_not_inputs({{"--out", a.out}}, scene_inputs(scene_args));
  AtomicFile file(a.out);  // an unwritable path fails before the work

  Scene scene = load_scene(scene_args.scene, scene_args.options());
  const double load_s = total.seconds();
  print_warnings(scene.warnings);
  const SampleSet set = make_sample_set(scene.mesh, a.params);
  print_warnings(set.warnings);
  write_sample_set_csv(file.stream(), scene.mesh, set);
  file.commit();

  Json j;
  j["command"] = "samples";
  j["threads"] = limit.threads();
  j["scene"] = scene.source;
  j["out"] = a.out;
  j.update(sample_set_json(a.params, set));
  j["time_s"] = {{"load", load_s}, {"total", total.seconds()}};
  std::ostream& text = out.json ? std::cerr : std::cout;
  text << set.points.size() << " points (" << set.area_points << " by area, " << set.edge_points
       << " near edges) -> " << a.out << ": ";
  for (size_t r = 0; r < kRegions; ++r)
    text << (r ? ", " : "") << region_name(Region(r)) << " " << set.region_points[r];
  text << "; edges: " << set.crease_edges << " crease, " << set.boundary_edges << " boundary, "
       << set.connected_edges << " connected at alpha " << a.params.partition.alpha_deg << "\n";
  if (out.json) print_json(j);
}

}  // namespace

void add_samples_command(CLI::App& app) {
  auto scene_args = std::make_shared<SceneArgs>();
  auto args = std::make_shared<SamplesArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "samples",
      "Surface query points stratified by area plus a share near creases and boundaries, each "
      "tagged interior, crease or boundary");
  add_scene_args(*cmd, *scene_args);
  add_integer_option(*cmd, "--n", args->params.n, "Points in the set (>= 1)")->required();
  add_partition_args(*cmd, args->params.partition);
  // The regions depend on alpha: it must be the one the estimates use.
  cmd->get_option("--alpha")->required();
  cmd->add_option("--edge-dist", args->params.edge_dist,
                  "d, scene units: points within d of a crease or boundary edge are in its "
                  "region, and the edge points lie within d of an edge")
      ->required();
  cmd->add_option("--edge-fraction", args->params.edge_fraction,
                  "Share of the points drawn near crease and boundary edges, [0, 1]");
  add_integer_option(*cmd, "--seed", args->params.seed, "Random seed of the points");
  cmd->add_option("--out", args->out, "Surface query CSV: x,y,z,nx,ny,nz,face,region")->required();
  add_output_args(*cmd, *out);
  cmd->callback([scene_args, args, out] { run(*scene_args, *args, *out); });
}

}  // namespace pmlab::cli
