// pmlab render: an image of the scene lit directly by shadow rays and
// indirectly by the photon maps (precomputed irradiance by default), or the
// partition (--show partitions) and the polygons' edges (--show wireframe).
#include <tbb/enumerable_thread_specific.h>

#include <iostream>

#include "base/atomic_file.h"
#include "base/comm.h"
#include "base/error.h"
#include "base/image.h"
#include "base/memory_budget.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/integer_option.h"
#include "cli/pipeline.h"
#include "photon/distributed_render.h"
#include "photon/query_answer.h"
#include "photon/query_routing.h"
#include "photon/render.h"
#include "scene/camera.h"

namespace pmlab::cli {

namespace {

struct RenderArgs {
  PipelineArgs pipeline;
  RenderParams render;
  std::string show = "shaded", camera, out;
  bool precompute = true;
};

void run(RenderArgs& a, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  a.render.show = parse_show(a.show);
  a.render.seed = a.pipeline.photons.params.seed;  // one --seed for the photons and the pixels
  check_render_params(a.render);
  check_image_extension(a.out, "--out");
  check_memory(
      image_bytes(a.render.width, a.render.height),
      "--width " + std::to_string(a.render.width) + " --height " + std::to_string(a.render.height),
      std::to_string(image_bytes(1, 1)) + " B per pixel");
  std::vector<NamedPath> inputs = scene_inputs(a.pipeline.scene);
  inputs.push_back({"--photons-in", a.pipeline.photons.photons_in});
  check_outputs_are_not_inputs({{"--out", a.out}}, inputs);
  const bool shaded = a.render.show != Show::partitions;
  a.pipeline.params.precompute = shaded && a.precompute;
  std::unique_ptr<Pipeline> p = load_stage(a.pipeline);
  Camera camera = default_camera(p->scene);
  if (!a.camera.empty()) camera = parse_camera(a.camera, camera);
  const bool writer = world().rank() == 0 || !a.pipeline.distributed;
  // After every usage check (exit 2 first), before the work.
  if (writer) check_writable(a.out);  // an unwritable path fails here
  run_photon_stages(*p, a.pipeline);

  tbb::enumerable_thread_specific<EstimateScratch> scratch;
  const Pipeline& pl = *p;
  const PrecomputedIrradiance* pre = pl.precomputed.get();
  IrradianceLookup indirect = [&](const SurfacePoint& x) {
    EstimateScratch& s = scratch.local();
    QueryStats stats;
    return answer_query(*pl.estimator, pre, {x.position, x.normal, x.polygon}, s, stats).irradiance;
  };
  Stopwatch render;
  Image image;
  Json distributed;
  if (p->distributed) {
    // Each round's lookups answered by their maps' owners.
    const ResolveLookups resolve = [&](const std::vector<SurfacePoint>& points) {
      std::vector<SurfaceQuery> queries(points.size());
      for (size_t i = 0; i < points.size(); ++i)
        queries[i] = {points[i].position, points[i].normal, points[i].polygon};
      QueryStats stats;
      const std::vector<Estimate> answers = answer_distributed(
          world(), *pl.maps, pl.distributed->owner, *pl.estimator, pre, queries, stats, "lookups");
      std::vector<Rgb> e(answers.size());
      for (size_t i = 0; i < answers.size(); ++i) e[i] = answers[i].irradiance;
      return e;
    };
    const PixelRenderer renderer(p->scene.mesh, *p->embree, camera, a.render,
                                 p->maps->map_of_polygon());
    image = render_distributed(world(), renderer, a.render, resolve, 0);
    p->seconds["render"] = render.seconds();
    p->distributed->mine.estimate = p->seconds["render"];
    distributed = distributed_json(*p);
    if (!writer) return;
  } else {
    image = pmlab::render(p->scene.mesh, *p->embree, camera, a.render, indirect,
                          p->maps->map_of_polygon());
    p->seconds["render"] = render.seconds();
  }
  write_image(a.out, image, image_exposure(a.render));

  Json j;
  j["command"] = "render";
  j["threads"] = limit.threads();
  j.update(pipeline_json(*p, a.pipeline));
  j["width"] = a.render.width;
  j["height"] = a.render.height;
  j["samples"] = a.render.samples;
  j["light_samples"] = a.render.light_samples;
  j["final_gather"] = a.render.final_gather;
  j["show"] = show_name(a.render.show);
  j["indirect"] = shaded ? (p->precomputed ? "precomputed" : "estimate") : "none";
  j["out"] = a.out;
  if (p->distributed) j["distributed"] = distributed;
  p->seconds["total"] = total.seconds();
  j["time_s"] = stage_seconds_json(p->seconds);
  if (out.json) {
    std::cerr << pipeline_summary(*p);
    return print_json(j);
  }
  std::cout << pipeline_summary(*p) << a.render.width << " x " << a.render.height << " -> " << a.out
            << " in " << p->seconds["render"] << " s\n";
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render", "An image: direct light by shadow rays, indirect from the photon maps");
  add_pipeline_args(*cmd, args->pipeline);
  RenderParams& r = args->render;
  add_integer_option(*cmd, "--width", r.width, "Image width in pixels");
  add_integer_option(*cmd, "--height", r.height, "Image height in pixels");
  add_integer_option(*cmd, "--samples", r.samples, "Jittered camera rays per pixel");
  add_integer_option(*cmd, "--light-samples", r.light_samples, "Shadow rays per camera hit");
  add_integer_option(*cmd, "--final-gather", r.final_gather,
                     "Gather rays per camera hit (0: the irradiance lookup at the hit)");
  cmd->add_option("--exposure", r.exposure, "PNG: scale the radiance by this before sRGB");
  cmd->add_option("--show", args->show,
                  "shaded, partitions (every polygon in its photon map's colour) or wireframe "
                  "(shaded, with the polygons' edges)");
  cmd->add_option("--camera", args->camera,
                  "eye=x,y,z;look=x,y,z;up=x,y,z;fov=deg (any subset; the rest from the scene)");
  cmd->add_flag("--precompute,!--no-precompute", args->precompute,
                "Indirect light from the precomputed irradiance (else an estimate per lookup)");
  cmd->add_option("--out", args->out, "Image file: .png (sRGB) or .pfm (linear)")->required();
  add_output_args(*cmd, *out);
  cmd->callback([args, out] { run(*args, *out); });
}

}  // namespace pmlab::cli
