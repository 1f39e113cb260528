#include "study/scene_param.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "scene/builtin_scenes.h"
#include "study/sweep.h"

namespace pmlab {

void check_scene_param(const std::string& key, const std::string& spec) {
  auto ends_with = [&](const char* suffix) {
    const std::string s(suffix);
    return spec.size() >= s.size() && spec.compare(spec.size() - s.size(), s.size(), s) == 0;
  };
  if (ends_with(".toml") || ends_with(".obj")) return check_readable_param(key, spec, "the scene");
  if (is_builtin(spec)) return for_key(key, [&] { make_builtin(spec); });
  std::error_code ec;
  if (std::filesystem::exists(spec, ec))
    throw ParamInputError(key, ": unknown scene format (pmlab reads .obj and .toml scene files)");
  std::string names;
  for (const std::string& n : builtin_names()) names += (names.empty() ? "" : ", ") + n;
  throw ParamError(key, " '" + spec + "': no such file, and not a built-in scene (" + names +
                            ")");  // as load_scene says it
}

void check_readable_param(const std::string& key, const std::string& path,
                          const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ParamInputError(key, ": is a directory, not " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParamInputError(key, ": cannot read " + what + " (" + std::strerror(errno) + ")");
}

}  // namespace pmlab
