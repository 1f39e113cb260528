// pmlab scene: what a scene holds and how it is connected.
#include <iomanip>
#include <iostream>

#include "cli/cli_common.h"
#include "scene/scene_stats.h"
#include "base/stopwatch.h"

namespace pmlab::cli {

namespace {

Json to_json(const Vec3d& v) {
  return {v.x, v.y, v.z};
}
Json to_json(const Rgb& c) {
  return {c.r, c.g, c.b};
}

void run(const SceneArgs& scene_args, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  Scene scene = load_scene(scene_args.scene, scene_args.options());
  const double load_s = total.seconds();
  print_warnings(scene.warnings);
  SceneStats s = scene_stats(scene.mesh);

  Json j = {
      {"command", "scene"},
      {"scene", scene.source},
      {"threads", limit.threads()},
      {"polygons", s.polygons},
      {"triangles", s.triangles},
      {"vertices", s.vertices},
      {"welded_vertices", s.welded_vertices},
      {"area", s.area},
      {"bbox_min", to_json(s.bbox_min)},
      {"bbox_max", to_json(s.bbox_max)},
      {"lights", s.lights},
      {"emitted_power", to_json(s.emitted_power)},
      {"boundary_edges", s.boundary_edges},
      {"manifold_edges", s.manifold_edges},
      {"nonmanifold_edges", s.nonmanifold_edges},
      {"degenerate_polygons", s.degenerate_polygons},
      {"inconsistent_edges", s.inconsistent_edges},
      {"materials", scene.mesh.materials.size()},
      {"groups", scene.mesh.groups.size()},
      {"warnings", scene.warnings},
  };
  j["time_s"] = {{"load", load_s}, {"total", total.seconds()}};
  if (out.json) return print_json(j);

  std::ostream& os = std::cout;
  for (const auto& [key, value] : j.items()) {
    if (key == "command" || key == "warnings" || key == "time_s") continue;
    os << std::left << std::setw(20) << key
       << (value.is_string() ? value.get<std::string>() : value.dump()) << "\n";
  }
}

}  // namespace

void add_scene_command(CLI::App& app) {
  auto scene_args = std::make_shared<SceneArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd =
      app.add_subcommand("scene", "Summarise a scene: sizes, lights, emitted power, edge topology");
  add_scene_args(*cmd, *scene_args);
  add_output_args(*cmd, *out);
  cmd->callback([scene_args, out] { run(*scene_args, *out); });
}

}  // namespace pmlab::cli
