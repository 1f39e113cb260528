// Scene TOML files through load_scene, the mesh and the statistics. Beside
// the input (scene.toml) the scratch directory holds box.obj and box.mtl for
// [[mesh]] path = "box.obj". A load that succeeds must give a mesh whose ids
// are in range and whose positions are finite.
#include <toml++/toml.h>

#include <cmath>
#include <cstdlib>

#include "base/spec.h"
#include "fuzz_support.h"
#include "scene/scene.h"
#include "scene/scene_stats.h"

using namespace pmlab;

namespace {

const char kBoxObj[] =
    "mtllib box.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "g box\nusemtl white\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\n"
    "usemtl red\nf 2 3 7 6\nf 1 5 8 4\n";
const char kBoxMtl[] = "newmtl white\nKd 0.7 0.7 0.7\nnewmtl red\nKd 0.6 0.1 0.1\n";

// A terrain built-in of more than 64 cells a side takes seconds under the
// sanitizers: skipped as slow, not as wrong (spec_fuzz reads its parameters).
bool too_slow(const std::string& text) {
  toml::table t;
  try {
    t = toml::parse(text);
  } catch (const toml::parse_error&) {
    return false;
  }
  const toml::array* meshes = t["mesh"].as_array();
  if (!meshes) return false;
  for (const toml::node& m : *meshes) {
    const toml::table* mt = m.as_table();
    if (!mt) continue;
    const toml::node* b = mt->get("builtin");
    if (!b || !b->is_string()) continue;
    try {
      const Spec spec = parse_spec(b->as_string()->get());
      if (spec.name != "terrain") continue;
      for (const auto& [k, v] : spec.params)
        if (k == "n" && std::strtod(v.c_str(), nullptr) > 64) return true;
    } catch (const UsageError&) {
    }
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool box = [] {
    fuzz::write_input("box.obj", kBoxObj);
    fuzz::write_input("box.mtl", kBoxMtl);
    return true;
  }();
  (void)box;
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (too_slow(text)) return 0;
  const std::string path = fuzz::write_input("scene.toml", text);
  fuzz::refused_or_ran([&] {
    const Scene scene = load_scene(path);
    fuzz::check_mesh(scene.mesh);
    if (scene.camera && (!isfinite(scene.camera->eye) || !isfinite(scene.camera->look) ||
                         !isfinite(scene.camera->up)))
      fuzz::fail("the camera is not finite");
    const SceneStats s = scene_stats(scene.mesh);
    if (s.polygons != scene.mesh.polygon_count() || !std::isfinite(s.area))
      fuzz::fail("scene statistics disagree with the mesh");
  });
  return 0;
}
