// pmlab irradiance: the indirect irradiance at surface query points from the
// photon maps (Jensen's estimate), or with --precompute from the nearest
// precomputed photon (Christensen). Output: the estimate CSV
// (photon/estimate_file.h), the query columns plus e_r,e_g,e_b,n_found,r2;
// with --precompute n_found is 1 when a precomputed photon answered (0
// otherwise) and r2 its squared distance.
#include <iostream>
#include <optional>

#include "base/atomic_file.h"
#include "base/comm.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/pipeline.h"
#include "photon/estimate_file.h"
#include "photon/query_answer.h"
#include "photon/query_routing.h"
#include "photon/surface_queries.h"

namespace pmlab::cli {

namespace {

struct IrradianceArgs {
  PipelineArgs pipeline;
  std::string queries, out;
  bool precompute = false;
};

void run(IrradianceArgs& a, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  a.pipeline.params.precompute = a.precompute;
  std::vector<NamedPath> inputs = scene_inputs(a.pipeline.scene);
  inputs.push_back({"--photons-in", a.pipeline.photons.photons_in});
  inputs.push_back({"--queries", a.queries});
  check_outputs_are_not_inputs({{"--out", a.out}}, inputs);
  std::unique_ptr<Pipeline> p = load_stage(a.pipeline);
  // A distributed run: rank 0 reads the queries and writes the answers.
  const bool writer = world().rank() == 0 || !a.pipeline.distributed;
  std::optional<AtomicFile> file;
  if (writer) file.emplace(a.out);  // an unwritable path fails before the work
  Stopwatch read;
  SurfaceQueryFile queries;
  if (writer)
    queries = read_surface_queries(a.queries, p->scene.mesh, *p->embree, estimate_columns());
  p->seconds["load"] += read.seconds();
  run_photon_stages(*p, a.pipeline);

  Stopwatch estimate;
  const size_t n = queries.queries.size();
  QueryStats stats;
  const PrecomputedIrradiance* pre = p->precomputed.get();
  std::vector<Estimate> results;
  if (p->distributed) {
    results = answer_distributed(world(), *p->maps, p->distributed->owner, *p->estimator, pre,
                                 queries.queries, stats, "irradiance");
    const std::vector<uint64_t> sum = all_sum(
        world(), std::vector<uint64_t>{stats.queries, stats.nodes_visited, stats.distances});
    stats = {sum[0], sum[1], sum[2]};
  } else {
    results = answer_queries(*p->estimator, pre, queries.queries, stats, "irradiance");
  }
  p->seconds["estimate"] = estimate.seconds();
  Json distributed;
  if (p->distributed) {
    p->distributed->mine.estimate = p->seconds["estimate"];
    distributed = distributed_json(*p);
  }
  if (!writer) return;

  write_estimate_csv(file->stream(), queries, results);
  file->commit();

  Json j;
  j["command"] = "irradiance";
  j["threads"] = limit.threads();
  j.update(pipeline_json(*p, a.pipeline));
  j["queries"] = n;
  j["precomputed"] = a.precompute;
  j["nodes_per_query"] = double(stats.nodes_visited) / double(std::max<uint64_t>(stats.queries, 1));
  j["estimate_us_per_query"] = 1e6 * p->seconds["estimate"] / double(n);
  p->seconds["total"] = total.seconds();
  j["time_s"] = stage_seconds_json(p->seconds);
  if (p->distributed) j["distributed"] = distributed;
  if (out.json) {
    std::cerr << pipeline_summary(*p);
    return print_json(j);
  }
  std::cout << pipeline_summary(*p) << n << " queries -> " << a.out << " in "
            << p->seconds["estimate"] << " s\n";
}

}  // namespace

void add_irradiance_command(CLI::App& app) {
  auto args = std::make_shared<IrradianceArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand("irradiance",
                                     "Indirect irradiance at surface points from the photon maps");
  add_pipeline_args(*cmd, args->pipeline);
  cmd->add_flag("--precompute", args->precompute,
                "Answer from the precomputed irradiance (Christensen) instead of estimating");
  cmd->add_option("--queries", args->queries,
                  "Surface query CSV: x,y,z,nx,ny,nz,face (face -1: found along -n); extra "
                  "columns are carried through")
      ->required();
  cmd->add_option("--out", args->out, "Irradiance CSV: the query columns + e_r,e_g,e_b,n_found,r2")
      ->required();
  add_output_args(*cmd, *out);
  cmd->callback([args, out] { run(*args, *out); });
}

}  // namespace pmlab::cli
