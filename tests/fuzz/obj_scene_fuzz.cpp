// OBJ + MTL through the loader, the mesh and `pmlab scene`'s statistics. The
// input is the OBJ, then optionally a line "--8<--" and the MTL it names as
// `mtllib scene.mtl`. A load that succeeds must give every face of the file
// as one polygon with all its vertices (the class of silent corruption issue
// 14 is about), and a mesh whose ids are all in range.
#include <cmath>
#include <cstdio>

#include "fuzz_support.h"
#include "scene/obj_loader.h"
#include "scene/scene_stats.h"

using namespace pmlab;

namespace {

// The vertex count of every `f` line, as the OBJ format reads it; false when
// a line holds bytes (control characters, NUL) whose reading is not settled
// enough to compare against.
bool face_sizes(const std::string& obj, std::vector<size_t>& sizes) {
  size_t start = 0;
  while (start <= obj.size()) {
    size_t end = obj.find('\n', start);
    if (end == std::string::npos) end = obj.size();
    std::string line = obj.substr(start, end - start);
    if (start == 0 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 BOM
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (char c : line)
      if ((unsigned char)c < 0x20 && c != '\t') return false;
    if (line.find('\\') != std::string::npos) return false;  // continuation lines
    size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line[i] != 'f') continue;
    if (i + 1 < line.size() && line[i + 1] != ' ' && line[i + 1] != '\t') continue;
    size_t n = 0;
    for (size_t k = i + 1; k < line.size();) {
      k = line.find_first_not_of(" \t", k);
      if (k == std::string::npos || line[k] == '#') break;  // a comment ends the references
      ++n;
      k = line.find_first_of(" \t", k);
    }
    sizes.push_back(n);
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string> parts = fuzz::split_input(data, size, 2);
  const std::string obj = fuzz::write_input("scene.obj", parts[0]);
  const std::string mtl = fuzz::scratch_dir() + "/scene.mtl";
  if (parts.size() > 1)
    fuzz::write_input("scene.mtl", parts[1]);
  else
    std::remove(mtl.c_str());

  fuzz::refused_or_ran([&] {
    std::vector<std::string> warnings;
    const PolygonSoup soup = load_obj(obj, warnings);
    fuzz::check_soup(soup);
    std::vector<size_t> sizes;
    if (face_sizes(parts[0], sizes)) {
      if (sizes.size() != soup.polygon_count())
        fuzz::fail("the file has " + std::to_string(sizes.size()) + " faces, the soup " +
                   std::to_string(soup.polygon_count()));
      for (size_t i = 0; i < sizes.size(); ++i)
        if (soup.offsets[i + 1] - soup.offsets[i] != sizes[i])
          fuzz::fail("face " + std::to_string(i) + " has " + std::to_string(sizes[i]) +
                     " vertices in the file, " +
                     std::to_string(soup.offsets[i + 1] - soup.offsets[i]) + " in the soup");
    }
    const Mesh mesh = build_mesh(soup);
    fuzz::check_mesh(mesh);
    const SceneStats s = scene_stats(mesh);
    if (s.polygons != mesh.polygon_count() || s.triangles != mesh.triangles.size() ||
        s.degenerate_polygons > s.polygons || s.lights > s.polygons || !std::isfinite(s.area) ||
        s.area < 0)
      fuzz::fail("scene statistics disagree with the mesh");
  });
  return 0;
}
