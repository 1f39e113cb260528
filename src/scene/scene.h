// A scene: its mesh, camera, and what loading it had to say. load_scene takes
// a built-in spec, an OBJ file or a TOML scene file.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "base/rgb.h"
#include "scene/camera.h"
#include "scene/mesh.h"

namespace pmlab {

struct EmitterOverride {
  std::string material;
  Rgb radiance;
};

struct SceneOptions {
  MeshOptions mesh;
  std::vector<EmitterOverride> emitters;  // --emitter MATERIAL=R[,G,B]
  float albedo_scale = 1;                 // --albedo-scale F
};

struct Scene {
  std::string source;  // the spec or path it came from
  Mesh mesh;
  std::optional<Camera> camera;
  std::vector<std::string> warnings;
};

// Throws UsageError for an unknown built-in or bad option, InputError for bad
// data. Albedo above 1 is a warning here (see check_traceable).
Scene load_scene(const std::string& spec, const SceneOptions& options = {});

// Parses "MATERIAL=R[,G,B]" (a single value is grey). Throws UsageError.
EmitterOverride parse_emitter(const std::string& text);

// The scene's camera, or for a scene without one a view from in front (+z)
// of its bounding box (pmlab render and pmlab reference --image).
Camera default_camera(const Scene& scene);

// For every command that traces photons: throws InputError when the scene has
// no emitter or an albedo above 1.
void check_traceable(const Scene& scene);

// Emitted power (W) of a polygon and of the scene: pi * area * radiance,
// one-sided Lambertian emitters.
Rgb emitted_power(const Mesh& mesh, uint32_t polygon);
Rgb emitted_power(const Mesh& mesh);

}  // namespace pmlab
