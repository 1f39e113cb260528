#include "scene/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "base/error.h"
#include "base/spec.h"
#include "scene/builtin_scenes.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"

namespace fs = std::filesystem;

namespace pmlab {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

std::string rgb_text(const Rgb& c) {
  std::ostringstream s;
  s << "(" << c.r << ", " << c.g << ", " << c.b << ")";
  return s.str();
}

std::string builtin_list() {
  std::string list;
  for (const std::string& n : builtin_names()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

void apply_options(const std::string& source, PolygonSoup& soup, const SceneOptions& options,
                   std::vector<std::string>& warnings) {
  if (!(options.albedo_scale >= 0) || !std::isfinite(options.albedo_scale))
    throw ParamError("albedo_scale", ": must be a finite number >= 0");
  for (const EmitterOverride& e : options.emitters) {
    auto it = std::find_if(soup.materials.begin(), soup.materials.end(),
                           [&](const Material& m) { return m.name == e.material; });
    if (it == soup.materials.end()) {
      std::string names;
      for (const Material& m : soup.materials) names += (names.empty() ? "" : ", ") + m.name;
      throw ParamError("emitter", ": " + source + " has no material '" + e.material +
                                      "' (materials: " + (names.empty() ? "none" : names) + ")");
    }
    it->emission = e.radiance;
  }
  for (Material& m : soup.materials) {
    m.albedo = m.albedo * options.albedo_scale;
    if (!m.albedo.isfinite() || m.albedo.min_component() < 0)
      throw InputError(source + ": material '" + m.name + "': albedo " + rgb_text(m.albedo) +
                       " must be finite and >= 0");
    if (!m.emission.isfinite() || m.emission.min_component() < 0)
      throw InputError(source + ": material '" + m.name + "': emission " + rgb_text(m.emission) +
                       " must be finite and >= 0");
    if (m.albedo.max_component() > 1)
      warnings.push_back(source + ": warning: material '" + m.name + "' has albedo " +
                         rgb_text(m.albedo) + " above 1; commands that trace photons refuse it");
  }
}

}  // namespace

EmitterOverride parse_emitter(const std::string& text) {
  size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0)
    throw ParamError("emitter", " '" + text + "': expected MATERIAL=R[,G,B]");
  EmitterOverride e;
  e.material = text.substr(0, eq);
  std::vector<float> v;
  std::istringstream in(text.substr(eq + 1));
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    float f = std::strtof(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(f) || f < 0)
      throw ParamError("emitter", " '" + text + "': '" + item + "' is not a finite number >= 0");
    v.push_back(f);
  }
  if (v.size() == 1) v = {v[0], v[0], v[0]};
  if (v.size() != 3)
    throw ParamError("emitter", " '" + text + "': expected 1 or 3 radiance values");
  e.radiance = {v[0], v[1], v[2]};
  return e;
}

Scene load_scene(const std::string& spec, const SceneOptions& options) {
  Scene scene;
  scene.source = spec;
  PolygonSoup soup;
  if (ends_with(spec, ".toml")) {
    SceneFile f = load_scene_file(spec, scene.warnings);
    soup = std::move(f.soup);
    scene.camera = f.camera;
  } else if (ends_with(spec, ".obj")) {
    soup = load_obj(spec, scene.warnings);
  } else if (is_builtin(spec)) {
    BuiltinScene b = make_builtin(spec);
    soup = std::move(b.soup);
    scene.camera = b.camera;
  } else if (fs::exists(spec)) {
    throw InputError(spec + ": unknown scene format (pmlab reads .obj and .toml scene files)");
  } else {
    throw ParamError("scene", " '" + spec + "': no such file, and not a built-in scene (" +
                                  builtin_list() + ")");
  }
  apply_options(spec, soup, options, scene.warnings);
  if (!(options.mesh.weld >= 0) || !std::isfinite(options.mesh.weld))
    throw ParamError("weld", ": must be a finite number >= 0");
  scene.mesh = build_mesh(soup, options.mesh);
  const Vec3d half = scene.mesh.bbox_max - scene.mesh.offset;
  if (!within_range(half, kSceneRange)) {
    std::ostringstream what;
    what << spec << ": the geometry reaches " << std::max({half.x, half.y, half.z})
         << " from its centre; pmlab traces scenes within +-" << kSceneRange
         << " of it (an eighth of Embree's ray range)";
    throw InputError(what.str());
  }
  return scene;
}

Camera default_camera(const Scene& scene) {
  if (scene.camera) return *scene.camera;
  const Mesh& m = scene.mesh;
  Camera c;
  c.look = (m.bbox_min + m.bbox_max) * 0.5;
  c.eye = c.look + Vec3d(0, 0, 1.2 * length(m.bbox_max - m.bbox_min));
  return c;
}

void check_traceable(const Scene& scene) {
  const Mesh& mesh = scene.mesh;
  for (const Material& m : mesh.materials)
    if (m.albedo.max_component() > 1)
      throw InputError(scene.source + ": material '" + m.name + "' has albedo " +
                       rgb_text(m.albedo) + " above 1: photon tracing would not terminate");
  if (emitted_power(mesh).is_black())
    throw InputError(scene.source +
                     ": no emitting polygon (name one with --emitter MATERIAL=R[,G,B])");
}

Rgb emitted_power(const Mesh& mesh, uint32_t polygon) {
  if (mesh.degenerate[polygon]) return {};
  return mesh.material_of(polygon).emission * float(M_PI * mesh.areas[polygon]);
}

Rgb emitted_power(const Mesh& mesh) {
  Rgb sum;
  for (uint32_t p = 0; p < mesh.polygon_count(); ++p) sum += emitted_power(mesh, p);
  return sum;
}

}  // namespace pmlab
