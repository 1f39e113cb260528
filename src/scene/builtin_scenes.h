// Scenes generated in code from published numbers, so that every study runs
// without data files. Each documents its polygon order (the face index of the
// query and output formats).
#pragma once

#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/polygon_soup.h"

namespace pmlab {

struct BuiltinScene {
  PolygonSoup soup;
  Camera camera;
};

// The names accepted by make_builtin, for messages and --help.
const std::vector<std::string>& builtin_names();
bool is_builtin(const std::string& spec);  // true when the spec's name is a built-in

// Builds a built-in from its spec ("furnace:le=1,rho=0.5"). Throws UsageError
// for an unknown name (listing the names) or an unknown or invalid parameter.
BuiltinScene make_builtin(const std::string& spec);

}  // namespace pmlab
