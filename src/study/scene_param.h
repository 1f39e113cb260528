// Checks of the sweep parameters that name files and scenes, made at
// validation without loading anything (the scene and index kinds share them).
#pragma once

#include <string>

namespace pmlab {

// A scene parameter `key`, told apart as load_scene tells its sources apart:
// a .toml or .obj file must open for reading (ParamInputError), a built-in
// must parse (ParamError), anything else is refused as load_scene refuses it.
void check_scene_param(const std::string& key, const std::string& spec);

// The file a parameter names opens for reading and is not a directory
// (ParamInputError naming `key`; `what` says what the file is).
void check_readable_param(const std::string& key, const std::string& path, const std::string& what);

}  // namespace pmlab
