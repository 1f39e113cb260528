#include "scene/obj_loader.h"

#include <tiny_obj_loader.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/error.h"

namespace fs = std::filesystem;

namespace pmlab {

namespace {

std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream in(line);
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

// Strict: the whole token must be a number.
bool parse_double(const std::string& s, double& out) {
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0';
}

bool parse_long(const std::string& s, long& out) {
  errno = 0;
  char* end = nullptr;
  out = std::strtol(s.c_str(), &end, 10);
  return !s.empty() && *end == '\0' && errno != ERANGE;
}

// Reads the numbers after the keyword; a bad one is an InputError at file:line.
std::vector<double> numbers(const std::vector<std::string>& tokens, const std::string& file,
                            long line, const std::string& what) {
  std::vector<double> v;
  for (size_t i = 1; i < tokens.size(); ++i) {
    double d;
    if (!parse_double(tokens[i], d))
      throw InputError(located(file, line, "non-numeric " + what + " '" + tokens[i] + "'"));
    if (std::isnan(d)) throw InputError(located(file, line, "NaN " + what));
    if (std::isinf(d)) throw InputError(located(file, line, "infinite " + what));
    // Stored as float (by tinyobjloader, then by the mesh).
    if (std::isinf(float(d))) throw InputError(located(file, line, what + " outside float range"));
    v.push_back(d);
  }
  return v;
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(std::move(l));
  }
  if (in.bad()) throw InputError(path + ": read error");
  return lines;
}

// The checks tinyobjloader does not make, with line numbers. Returns the face
// count and the mtllib file names.
size_t check_obj(const std::string& path, const std::vector<std::string>& lines,
                 std::vector<std::string>& mtllibs) {
  size_t vertices = 0;
  for (const std::string& l : lines)
    if (l.size() > 1 && l[0] == 'v' && (l[1] == ' ' || l[1] == '\t')) ++vertices;

  size_t seen = 0, faces = 0;
  for (size_t n = 0; n < lines.size(); ++n) {
    const long line = long(n + 1);
    std::vector<std::string> t = split_ws(lines[n]);
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == "v") {
      std::vector<double> c = numbers(t, path, line, "coordinate");
      if (c.size() < 3)
        throw InputError(located(
            path, line, "vertex with " + std::to_string(c.size()) + " coordinates (3 needed)"));
      ++seen;
    } else if (t[0] == "f") {
      if (t.size() < 4)
        throw InputError(
            located(path, line,
                    "face with " + std::to_string(t.size() - 1) + " vertices (at least 3 needed)"));
      for (size_t i = 1; i < t.size(); ++i) {
        long idx;
        std::string head = t[i].substr(0, t[i].find('/'));
        if (!parse_long(head, idx))
          throw InputError(located(path, line, "non-numeric vertex index '" + t[i] + "'"));
        if (idx == 0) throw InputError(located(path, line, "vertex index 0 (OBJ counts from 1)"));
        if ((idx > 0 && size_t(idx) > vertices) || (idx < 0 && size_t(-idx) > seen))
          throw InputError(located(path, line,
                                   "vertex index " + head + " out of range (" +
                                       std::to_string(idx > 0 ? vertices : seen) + " vertices)"));
      }
      ++faces;
    } else if (t[0] == "mtllib") {
      // A file name may contain spaces; tinyobjloader takes the first name.
      mtllibs.push_back(lines[n].substr(lines[n].find("mtllib") + 6));
      std::string& name = mtllibs.back();
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t") + 1);
    }
  }
  return faces;
}

// Kd and Ke must be finite and non-negative.
void check_mtl(const std::string& path) {
  std::vector<std::string> lines = read_lines(path);
  for (size_t n = 0; n < lines.size(); ++n) {
    std::vector<std::string> t = split_ws(lines[n]);
    if (t.empty() || (t[0] != "Kd" && t[0] != "Ke")) continue;
    for (double d : numbers(t, path, long(n + 1), t[0] + " value"))
      if (d < 0) throw InputError(located(path, long(n + 1), "negative " + t[0]));
  }
}

}  // namespace

PolygonSoup load_obj(const std::string& path, std::vector<std::string>& warnings) {
  std::vector<std::string> lines = read_lines(path);
  std::vector<std::string> mtllibs;
  const size_t faces = check_obj(path, lines, mtllibs);
  lines.clear();
  const fs::path dir = fs::path(path).parent_path();
  for (const std::string& m : mtllibs) {
    if (fs::exists(dir / m))
      check_mtl((dir / m).string());
    else
      warnings.push_back(path + ": warning: material library '" + m +
                         "' not found; default materials used");
  }

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  config.mtl_search_path = dir.string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config))
    throw InputError(path + ": " + (reader.Error().empty() ? "cannot parse" : reader.Error()));
  std::istringstream warn(reader.Warning());
  for (std::string w; std::getline(warn, w);)
    if (!w.empty() && w.find("] not found in a path") == std::string::npos)  // said above
      warnings.push_back(path + ": warning: " + w);

  PolygonSoup soup;
  const auto& v = reader.GetAttrib().vertices;
  soup.positions.reserve(v.size() / 3);
  for (size_t i = 0; i + 2 < v.size(); i += 3) soup.add_vertex({v[i], v[i + 1], v[i + 2]});

  std::vector<uint32_t> material_ids;
  for (const tinyobj::material_t& m : reader.GetMaterials()) {
    uint32_t id = soup.material_id(m.name);
    soup.materials[id].albedo = {float(m.diffuse[0]), float(m.diffuse[1]), float(m.diffuse[2])};
    soup.materials[id].emission = {float(m.emission[0]), float(m.emission[1]),
                                   float(m.emission[2])};
    material_ids.push_back(id);
  }
  std::vector<uint32_t> ring;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const uint32_t group = soup.group_id(shape.name);
    size_t k = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      ring.clear();
      for (unsigned i = 0; i < shape.mesh.num_face_vertices[f]; ++i)
        ring.push_back(uint32_t(shape.mesh.indices[k++].vertex_index));
      int m = shape.mesh.material_ids.empty() ? -1 : shape.mesh.material_ids[f];
      uint32_t material =
          m >= 0 && size_t(m) < material_ids.size() ? material_ids[m] : soup.material_id("default");
      soup.add_polygon(ring, material, group);
    }
  }
  if (soup.polygon_count() != faces)
    throw InputError(path + ": tinyobjloader read " + std::to_string(soup.polygon_count()) +
                     " faces, the file has " + std::to_string(faces));
  return soup;
}

}  // namespace pmlab
