// TOML scene files: compose OBJ files and built-ins with transforms, add quad
// lights, override materials, set the camera. Format in README.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/polygon_soup.h"

namespace pmlab {

struct SceneFile {
  PolygonSoup soup;
  std::optional<Camera> camera;
};

// Throws InputError naming the file, key and line for a syntax error, an
// unknown key, a wrong type or a bad value. Paths are relative to the file.
SceneFile load_scene_file(const std::string& path, std::vector<std::string>& warnings);

}  // namespace pmlab
