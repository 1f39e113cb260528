// Scene files: TOML that composes OBJ files and built-ins and adds lights,
// material overrides and a camera.
//
// clang-format off
//   # paths are relative to this file
//   [[mesh]]
//   path = "room.obj"            # or: builtin = "cornell"  (exactly one of path / builtin)
//   translate = [0, 0, 0]        # optional
//   scale = 1.0                  # optional: a number or [sx, sy, sz], no component 0
//   rotate_deg = [0, 90, 0]      # optional: about x, then y, then z, in degrees
//   material = "white"           # optional: every polygon of this mesh uses materials.white
//   # or: material = { Walls = "white", Floor = "wood" }  (rename the mesh's own materials)
//
//   [[light]]
//   type = "quad"                # optional; the only type for now
//   corner = [x, y, z]
//   u = [ux, uy, uz]
//   v = [vx, vy, vz]             # vertices corner, corner+u, corner+u+v, corner+v; emits towards u x v
//   radiance = [r, g, b]         # or a single number (grey)
//
//   [materials.white]            # defines or overrides the material of that name in every mesh
//   albedo = [0.7, 0.7, 0.7]     # or a number
//   emission = [0, 0, 0]         # optional, or a number
//
//   [camera]
//   eye = [x, y, z]
//   look = [x, y, z]
//   up = [0, 1, 0]               # optional, default (0, 1, 0)
//   fov_deg = 40                 # optional, vertical, in (0, 180)
//
// Semantics:
// - Each mesh is scaled, then rotated (x, then y, then z; right-handed, so 90
//   degrees about y takes +x to -z), then translated. A scale with an odd
//   number of negative components mirrors the mesh; its polygons are then
//   reversed so that their fronts stay on the same side of the surface.
// - Meshes are appended in file order; groups and materials are merged by name
//   and the first definition of a material name wins.
// - `material = "NAME"` needs NAME in [materials] or among the materials of
//   some mesh (it then takes that definition). In the table form the keys must
//   be materials of that mesh; the values are new names, which keep the
//   renamed material's albedo and emission unless [materials] overrides them.
// - [materials.NAME] is applied after all meshes are appended and overrides
//   albedo and/or emission. A NAME no mesh uses is a warning. A NAME that only
//   a `material = "NAME"` introduces must give albedo.
// - Light i (0-based, in file order) becomes one polygon in group "light<i>"
//   with its own material "light<i>" (albedo 0, emission = radiance), added
//   after [materials].
// - The camera is [camera] when given, else that of the first built-in mesh,
//   moved with the mesh's transform, else none.
// clang-format on

#include "scene/scene_file.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "base/error.h"
#include "scene/builtin_scenes.h"
#include "scene/obj_loader.h"

namespace pmlab {

namespace {

namespace fs = std::filesystem;

// Every error names the scene file; this carries its path to the helpers.
struct Ctx {
  std::string file;
  std::vector<std::string>* warnings;
};

long line_of(const toml::node& n) {
  return long(n.source().begin.line);
}
long line_of(const toml::key& k) {
  return long(k.source().begin.line);
}

[[noreturn]] void fail(const Ctx& c, long line, const std::string& what) {
  throw InputError(located(c.file, line, what));
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void check_keys(const Ctx& c, const toml::table& t, const std::vector<std::string>& known,
                const std::string& where) {
  for (auto&& [key, node] : t) {
    (void)node;
    if (std::find(known.begin(), known.end(), key.str()) == known.end())
      fail(c, line_of(key),
           "unknown key '" + std::string(key.str()) + "' " + where + " (known: " + join(known) +
               ")");
  }
}

// TOML integers and floats are both numbers here; booleans are not.
std::optional<double> number_of(const toml::node& n) {
  if (auto i = n.as_integer()) return double(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

double get_number(const Ctx& c, const toml::node& n, const std::string& name) {
  std::optional<double> v = number_of(n);
  if (!v) fail(c, line_of(n), name + ": expected a number");
  if (!std::isfinite(*v)) fail(c, line_of(n), name + ": not a finite number");
  return *v;
}

// Only an array of exactly 3 numbers; `number_ok` also accepts one number for
// all three components.
Vec3d get_vec3(const Ctx& c, const toml::node& n, const std::string& name, bool number_ok = false) {
  const std::string expected = name + (number_ok ? ": expected a number or an array of 3 numbers"
                                                 : ": expected an array of 3 numbers");
  if (number_ok && number_of(n)) {
    double v = get_number(c, n, name);
    return {v, v, v};
  }
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) fail(c, line_of(n), expected);
  Vec3d v;
  for (int i = 0; i < 3; ++i) {
    const toml::node& e = (*a)[size_t(i)];
    if (!number_of(e)) fail(c, line_of(e), expected);
    v[i] = get_number(c, e, name);
  }
  return v;
}

// A colour (albedo, emission, radiance): a grey number or [r, g, b], not
// negative. Albedo above 1 is left to the scene loader to warn about.
Rgb get_rgb(const Ctx& c, const toml::node& n, const std::string& name) {
  Vec3d v = get_vec3(c, n, name, true);
  if (v.x < 0 || v.y < 0 || v.z < 0) fail(c, line_of(n), name + ": negative value");
  Rgb rgb(float(v.x), float(v.y), float(v.z));
  if (!rgb.isfinite()) fail(c, line_of(n), name + ": too large for a float");
  return rgb;
}

std::string get_string(const Ctx& c, const toml::node& n, const std::string& name) {
  const toml::value<std::string>* s = n.as_string();
  if (!s) fail(c, line_of(n), name + ": expected a string");
  if (s->get().empty()) fail(c, line_of(n), name + ": empty string");
  return s->get();
}

// cos and sin of an angle in degrees, exact at multiples of 90 so that
// axis-aligned geometry stays exactly axis-aligned (welding compares
// positions).
void cos_sin_deg(double deg, double& c, double& s) {
  double r = std::fmod(deg, 360.0);
  if (r < 0) r += 360.0;
  if (r == 0) {
    c = 1, s = 0;
  } else if (r == 90) {
    c = 0, s = 1;
  } else if (r == 180) {
    c = -1, s = 0;
  } else if (r == 270) {
    c = 0, s = -1;
  } else {
    const double rad = deg * (3.14159265358979323846 / 180.0);
    c = std::cos(rad), s = std::sin(rad);
  }
}

struct Transform {
  Vec3d scale{1, 1, 1};
  Vec3d rotate_deg{0, 0, 0};
  Vec3d translate{0, 0, 0};

  // Scale and rotation only: for directions such as the camera's up.
  Vec3d linear(Vec3d p) const {
    p = {p.x * scale.x, p.y * scale.y, p.z * scale.z};
    double c, s;
    cos_sin_deg(rotate_deg.x, c, s);
    p = {p.x, c * p.y - s * p.z, s * p.y + c * p.z};
    cos_sin_deg(rotate_deg.y, c, s);
    p = {c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
    cos_sin_deg(rotate_deg.z, c, s);
    p = {c * p.x - s * p.y, s * p.x + c * p.y, p.z};
    return p;
  }
  Vec3d point(const Vec3d& p) const { return linear(p) + translate; }
  bool mirrors() const { return scale.x * scale.y * scale.z < 0; }
};

// The mesh stores positions as floats: a finite double beyond float range
// would become infinite there and collapse the geometry without a word.
bool in_float_range(const Vec3d& p) {
  const double m = std::numeric_limits<float>::max();
  return std::fabs(p.x) <= m && std::fabs(p.y) <= m && std::fabs(p.z) <= m;  // false for NaN
}

void transform_soup(const Ctx& c, long line, const Transform& t, PolygonSoup& soup) {
  for (Vec3d& p : soup.positions) {
    p = t.point(p);
    if (!in_float_range(p))
      fail(c, line,
           "mesh: the transform (mesh.scale, mesh.translate) makes a position non-finite or "
           "outside float range");
  }
  if (t.mirrors())
    for (size_t i = 0; i < soup.polygon_count(); ++i)
      std::reverse(soup.indices.begin() + soup.offsets[i] + 1,
                   soup.indices.begin() + soup.offsets[i + 1]);
}

// Renames materials of one soup; materials that end up with the same name are
// merged (the first one's albedo and emission win, as in PolygonSoup::append).
void rename_materials(PolygonSoup& soup, const std::map<std::string, std::string>& renames) {
  PolygonSoup renamed;
  std::vector<uint32_t> map;
  for (const Material& m : soup.materials) {
    auto it = renames.find(m.name);
    const std::string name = it == renames.end() ? m.name : it->second;
    size_t before = renamed.materials.size();
    uint32_t id = renamed.material_id(name);
    if (renamed.materials.size() > before) {
      renamed.materials[id] = m;
      renamed.materials[id].name = name;
    }
    map.push_back(id);
  }
  for (uint32_t& id : soup.material) id = map[id];
  soup.materials = std::move(renamed.materials);
}

struct MaterialOverride {
  std::string name;
  std::optional<Rgb> albedo, emission;
  long line = 0;
};

std::vector<MaterialOverride> parse_materials(const Ctx& c, const toml::node& n) {
  const toml::table* t = n.as_table();
  if (!t) fail(c, line_of(n), "materials: expected a table of [materials.NAME] tables");
  std::vector<MaterialOverride> out;
  for (auto&& [key, node] : *t) {
    const std::string name(key.str());
    const std::string where = "materials." + name;
    const toml::table* m = node.as_table();
    if (!m) fail(c, line_of(key), where + ": expected a table ([" + where + "])");
    check_keys(c, *m, {"albedo", "emission"}, "in [" + where + "]");
    MaterialOverride o;
    o.name = name;
    o.line = line_of(*m) > 0 ? line_of(*m) : line_of(key);
    if (const toml::node* a = m->get("albedo")) o.albedo = get_rgb(c, *a, where + ".albedo");
    if (const toml::node* e = m->get("emission")) o.emission = get_rgb(c, *e, where + ".emission");
    out.push_back(o);
  }
  return out;
}

Camera parse_camera(const Ctx& c, const toml::node& n) {
  const toml::table* t = n.as_table();
  if (!t) fail(c, line_of(n), "camera: expected a table ([camera])");
  check_keys(c, *t, {"eye", "look", "up", "fov_deg"}, "in [camera]");
  Camera cam;
  const toml::node* eye = t->get("eye");
  const toml::node* look = t->get("look");
  if (!eye) fail(c, line_of(*t), "camera.eye is required");
  if (!look) fail(c, line_of(*t), "camera.look is required");
  cam.eye = get_vec3(c, *eye, "camera.eye");
  cam.look = get_vec3(c, *look, "camera.look");
  if (cam.eye == cam.look) fail(c, line_of(*look), "camera.look: equals camera.eye");
  if (const toml::node* up = t->get("up")) {
    cam.up = get_vec3(c, *up, "camera.up");
    if (length_squared(cross(cam.up, cam.look - cam.eye)) == 0)
      fail(c, line_of(*up), "camera.up: zero or parallel to the view direction");
  }
  if (const toml::node* fov = t->get("fov_deg")) {
    cam.fov_deg = get_number(c, *fov, "camera.fov_deg");
    if (!(cam.fov_deg > 0 && cam.fov_deg < 180))
      fail(c, line_of(*fov), "camera.fov_deg: must be in (0, 180)");
  }
  return cam;
}

// One [[mesh]] after loading, transforming and renaming; `single` is set by
// the string form of `material`, whose definition is resolved across meshes.
struct MeshEntry {
  PolygonSoup soup;
  std::optional<std::string> single;
  long single_line = 0;
};

MeshEntry load_mesh(const Ctx& c, const toml::table& t, std::optional<Camera>& builtin_camera) {
  check_keys(c, t, {"path", "builtin", "translate", "scale", "rotate_deg", "material"},
             "in [[mesh]]");
  const long line = line_of(t);
  const toml::node* path = t.get("path");
  const toml::node* builtin = t.get("builtin");
  if (path && builtin)
    fail(c, line_of(*builtin), "mesh: give either mesh.path or mesh.builtin, not both");
  if (!path && !builtin) fail(c, line, "mesh: one of mesh.path or mesh.builtin is required");

  // Parse everything before loading, so that a typo fails fast on big files.
  Transform tf;
  if (const toml::node* n = t.get("translate")) tf.translate = get_vec3(c, *n, "mesh.translate");
  if (const toml::node* n = t.get("rotate_deg")) tf.rotate_deg = get_vec3(c, *n, "mesh.rotate_deg");
  if (const toml::node* n = t.get("scale")) {
    tf.scale = get_vec3(c, *n, "mesh.scale", true);
    if (tf.scale.x == 0 || tf.scale.y == 0 || tf.scale.z == 0)
      fail(c, line_of(*n), "mesh.scale: must not be 0");
  }
  MeshEntry m;
  std::map<std::string, std::string> renames;
  std::map<std::string, long> rename_lines;
  const toml::node* material = t.get("material");
  if (material) {
    if (material->is_string()) {
      m.single = get_string(c, *material, "mesh.material");
      m.single_line = line_of(*material);
    } else if (const toml::table* r = material->as_table()) {
      for (auto&& [key, node] : *r) {
        const std::string from(key.str());
        renames[from] = get_string(c, node, "mesh.material." + from);
        rename_lines[from] = line_of(key);
      }
    } else {
      fail(c, line_of(*material),
           "mesh.material: expected a material name or a table { OLD = \"NEW\", ... }");
    }
  }

  if (path) {
    fs::path p = get_string(c, *path, "mesh.path");
    if (p.is_relative()) p = fs::path(c.file).parent_path() / p;
    m.soup = load_obj(p.string(), *c.warnings);
  } else {
    const std::string spec = get_string(c, *builtin, "mesh.builtin");
    BuiltinScene b;
    try {
      b = make_builtin(spec);
    } catch (const UsageError& e) {
      // Not a command-line mistake here: the scene file is the bad input.
      fail(c, line_of(*builtin), std::string("mesh.builtin: ") + e.what());
    }
    m.soup = std::move(b.soup);
    if (!builtin_camera) {
      Camera cam = b.camera;
      cam.eye = tf.point(cam.eye);
      cam.look = tf.point(cam.look);
      cam.up = tf.linear(cam.up);
      builtin_camera = cam;
    }
  }

  transform_soup(c, line, tf, m.soup);
  for (const auto& rename : renames) {
    const std::string& from =
        rename.first;  // not a structured binding: clang 14 cannot capture one
    bool found = std::any_of(m.soup.materials.begin(), m.soup.materials.end(),
                             [&](const Material& x) { return x.name == from; });
    if (!found) {
      std::vector<std::string> names;
      for (const Material& x : m.soup.materials) names.push_back("'" + x.name + "'");
      fail(c, rename_lines[from],
           "mesh.material: the mesh has no material '" + from + "' (it has: " + join(names) + ")");
    }
  }
  if (!renames.empty()) rename_materials(m.soup, renames);
  if (m.soup.polygon_count() == 0)
    c.warnings->push_back(located(c.file, line, "mesh has no polygons"));
  return m;
}

void add_light(const Ctx& c, const toml::table& t, size_t index, PolygonSoup& soup) {
  check_keys(c, t, {"type", "corner", "u", "v", "radiance"}, "in [[light]]");
  const long line = line_of(t);
  if (const toml::node* type = t.get("type")) {
    const std::string s = get_string(c, *type, "light.type");
    if (s != "quad") fail(c, line_of(*type), "light.type: unknown type '" + s + "' (known: quad)");
  }
  for (const char* key : {"corner", "u", "v", "radiance"})
    if (!t.get(key)) fail(c, line, std::string("light.") + key + " is required");
  const Vec3d corner = get_vec3(c, *t.get("corner"), "light.corner");
  const Vec3d u = get_vec3(c, *t.get("u"), "light.u");
  const Vec3d v = get_vec3(c, *t.get("v"), "light.v");
  const Rgb radiance = get_rgb(c, *t.get("radiance"), "light.radiance");
  // Relative, so that nearly parallel u and v with rounding noise still count.
  const double area = length(cross(u, v));
  if (!(area > 1e-12 * length(u) * length(v)))
    fail(c, line, "light: zero area (light.u and light.v are zero or parallel)");
  const Vec3d ps[4] = {corner, corner + u, corner + u + v, corner + v};
  for (const Vec3d& p : ps)
    if (!in_float_range(p)) fail(c, line, "light: a vertex is not finite or outside float range");

  const std::string name = "light" + std::to_string(index);
  if (std::any_of(soup.materials.begin(), soup.materials.end(),
                  [&](const Material& m) { return m.name == name; }))
    fail(c, line, "light: its material name '" + name + "' is already used by a mesh");
  const uint32_t material = soup.material_id(name);
  soup.materials[material].albedo = Rgb(0.f);
  soup.materials[material].emission = radiance;
  std::vector<uint32_t> ids;
  for (const Vec3d& p : ps) ids.push_back(soup.add_vertex(p));
  soup.add_polygon(ids, material, soup.group_id(name));
}

// The [[mesh]] / [[light]] entries: an array of tables, which is what the
// double brackets produce.
std::vector<const toml::table*> table_array(const Ctx& c, const toml::node& n,
                                            const std::string& name) {
  const std::string what = name + ": expected [[" + name + "]] tables";
  const toml::array* a = n.as_array();
  if (!a) fail(c, line_of(n), what);
  std::vector<const toml::table*> out;
  for (const toml::node& e : *a) {
    if (!e.is_table()) fail(c, line_of(e), what);
    out.push_back(e.as_table());
  }
  return out;
}

toml::table parse_toml(const Ctx& c) {
  std::error_code ec;
  if (fs::is_directory(c.file, ec)) fail(c, 0, "is a directory, not a scene file");
  std::ifstream in(c.file, std::ios::binary);
  if (!in) fail(c, 0, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(c, 0, "cannot read file");
  try {
    return toml::parse(text.str(), c.file);
  } catch (const toml::parse_error& e) {
    fail(c, long(e.source().begin.line), std::string(e.description()));
  }
}

}  // namespace

SceneFile load_scene_file(const std::string& path, std::vector<std::string>& warnings) {
  const Ctx c{path, &warnings};
  const toml::table root = parse_toml(c);
  check_keys(c, root, {"mesh", "light", "materials", "camera"}, "at the top level");

  std::vector<MaterialOverride> overrides;
  if (const toml::node* n = root.get("materials")) overrides = parse_materials(c, *n);
  SceneFile out;
  if (const toml::node* n = root.get("camera")) out.camera = parse_camera(c, *n);
  std::vector<const toml::table*> mesh_tables, light_tables;
  if (const toml::node* n = root.get("mesh")) mesh_tables = table_array(c, *n, "mesh");
  if (const toml::node* n = root.get("light")) light_tables = table_array(c, *n, "light");
  if (mesh_tables.empty() && light_tables.empty())
    fail(c, 0, "the scene has no [[mesh]] and no [[light]]");

  std::optional<Camera> builtin_camera;
  std::vector<MeshEntry> meshes;
  for (const toml::table* t : mesh_tables) meshes.push_back(load_mesh(c, *t, builtin_camera));
  if (!out.camera) out.camera = builtin_camera;

  // First definition of each material name among the meshes that keep their
  // own materials: what `material = "NAME"` starts from.
  std::map<std::string, Material> defined;
  for (const MeshEntry& m : meshes)
    if (!m.single)
      for (const Material& x : m.soup.materials) defined.emplace(x.name, x);
  auto find_override = [&](const std::string& name) {
    return std::find_if(overrides.begin(), overrides.end(),
                        [&](const MaterialOverride& o) { return o.name == name; });
  };
  for (MeshEntry& m : meshes) {
    if (!m.single) continue;
    const std::string& name = *m.single;
    auto o = find_override(name);
    Material def{name};
    if (auto d = defined.find(name); d != defined.end()) {
      def = d->second;
    } else if (o == overrides.end()) {
      fail(c, m.single_line,
           "mesh.material: no material '" + name + "' in [materials] or in any mesh");
    } else if (!o->albedo) {
      fail(c, o->line, "materials." + name + ".albedo is required: no mesh defines '" + name + "'");
    }
    m.soup.materials = {def};
    std::fill(m.soup.material.begin(), m.soup.material.end(), 0u);
  }
  for (const MeshEntry& m : meshes) out.soup.append(m.soup);

  for (const MaterialOverride& o : overrides) {
    auto it = std::find_if(out.soup.materials.begin(), out.soup.materials.end(),
                           [&](const Material& x) { return x.name == o.name; });
    if (it == out.soup.materials.end()) {
      warnings.push_back(located(path, o.line, "materials." + o.name + " is not used"));
      continue;
    }
    if (o.albedo) it->albedo = *o.albedo;
    if (o.emission) it->emission = *o.emission;
  }

  for (size_t i = 0; i < light_tables.size(); ++i) add_light(c, *light_tables[i], i, out.soup);
  return out;
}

}  // namespace pmlab
