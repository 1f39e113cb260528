#include "scene/scene_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "base/error.h"
#include "scene/builtin_scenes.h"
#include "scene/obj_loader.h"
#include "test_util.h"

namespace pmlab {
namespace {

using test::write_file;

// Two triangles in groups A and B with materials Red and Blue.
const char* kTriObj =
    "mtllib tri.mtl\n"
    "v 1 0 0\n"
    "v 0 1 0\n"
    "v 0 0 1\n"
    "g A\n"
    "usemtl Red\n"
    "f 1 2 3\n"
    "g B\n"
    "usemtl Blue\n"
    "f 3 2 1\n";
const char* kTriMtl =
    "newmtl Red\n"
    "Kd 0.8 0.1 0.1\n"
    "newmtl Blue\n"
    "Kd 0.1 0.1 0.8\n";
// One quad in group Q with material Red (the same name as in tri.obj).
const char* kQuadObj =
    "mtllib quad.mtl\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n"
    "g Q\n"
    "usemtl Red\n"
    "f 1 2 3 4\n";
const char* kQuadMtl = "newmtl Red\nKd 0.5 0 0\n";

void write_assets(const std::string& dir) {
  write_file(dir + "/tri.obj", kTriObj);
  write_file(dir + "/tri.mtl", kTriMtl);
  write_file(dir + "/quad.obj", kQuadObj);
  write_file(dir + "/quad.mtl", kQuadMtl);
}

// Writes the OBJ/MTL files into dir/ and the scene beside them.
std::string write_scene(const std::string& dir, const std::string& toml) {
  write_assets(dir);
  return write_file(dir + "/scene.toml", toml);
}

SceneFile load(const std::string& path) {
  std::vector<std::string> warnings;
  return load_scene_file(path, warnings);
}

void expect_near(const Vec3d& a, const Vec3d& b, double eps = 1e-12) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

Vec3d vertex(const PolygonSoup& s, size_t polygon, size_t k) {
  return s.positions[s.indices[s.offsets[polygon] + k]];
}

// Newell's method: the area-weighted normal of a polygon.
Vec3d newell_normal(const PolygonSoup& s, size_t polygon) {
  Vec3d n;
  const size_t count = s.offsets[polygon + 1] - s.offsets[polygon];
  for (size_t k = 0; k < count; ++k) {
    Vec3d a = vertex(s, polygon, k), b = vertex(s, polygon, (k + 1) % count);
    n += Vec3d{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
  }
  return n * 0.5;
}

const Material& material_of(const PolygonSoup& s, size_t polygon) {
  return s.materials[s.material[polygon]];
}

const Material* find_material(const PolygonSoup& s, const std::string& name) {
  for (const Material& m : s.materials)
    if (m.name == name) return &m;
  return nullptr;
}

void expect_rgb(const Rgb& a, const Rgb& b) {
  EXPECT_FLOAT_EQ(a.r, b.r);
  EXPECT_FLOAT_EQ(a.g, b.g);
  EXPECT_FLOAT_EQ(a.b, b.b);
}

TEST(SceneFile, BuiltinTransformedScaleRotateTranslate) {
  const BuiltinScene base = make_builtin("furnace");
  const std::string path = write_file("builtin/scene.toml",
                                      "[[mesh]]\n"
                                      "builtin = \"furnace\"\n"
                                      "scale = 2\n"
                                      "rotate_deg = [0, 90, 0]\n"
                                      "translate = [1, 2, 3]\n");
  const SceneFile sf = load(path);
  ASSERT_EQ(sf.soup.positions.size(), base.soup.positions.size());
  ASSERT_EQ(sf.soup.polygon_count(), base.soup.polygon_count());
  EXPECT_EQ(sf.soup.indices, base.soup.indices);  // not mirrored: order kept
  EXPECT_EQ(sf.soup.groups, base.soup.groups);
  for (size_t i = 0; i < base.soup.positions.size(); ++i) {
    const Vec3d p = base.soup.positions[i] * 2.0;
    // 90 degrees about y: +x -> -z, +z -> +x.
    expect_near(sf.soup.positions[i], Vec3d{p.z, p.y, -p.x} + Vec3d{1, 2, 3}, 1e-9);
  }
}

TEST(SceneFile, RotationAxesAndOrder) {
  // x first, then y: +y -> +z (about x) -> +x (about y). The other order
  // would give +z.
  const std::string path = write_scene("rot",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "rotate_deg = [90, 90, 0]\n");
  const SceneFile sf = load(path);
  expect_near(sf.soup.positions[1], {1, 0, 0});
  const SceneFile z = load(write_scene("rotz",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "rotate_deg = [0, 0, 90]\n"));
  expect_near(z.soup.positions[0], {0, 1, 0});  // +x -> +y about z
  const SceneFile y = load(write_scene("roty",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "rotate_deg = [0, 90, 0]\n"));
  EXPECT_EQ(y.soup.positions[0], (Vec3d{0, 0, -1}));  // exact at multiples of 90
}

TEST(SceneFile, NonUniformScaleAndMirror) {
  const SceneFile sf = load(write_scene("mirror",
                                        "[[mesh]]\npath = \"quad.obj\"\n"
                                        "scale = [-2, 3, 1]\n"));
  ASSERT_EQ(sf.soup.polygon_count(), 1u);
  expect_near(sf.soup.positions[2], {-2, 3, 0});
  // A mirror keeps the front side: the quad faced +z and still does.
  const Vec3d n = newell_normal(sf.soup, 0);
  EXPECT_GT(n.z, 0);
  EXPECT_NEAR(n.z, 6.0, 1e-12);
}

TEST(SceneFile, ObjByRelativePathKeepsGroupsAndMaterials) {
  const std::string path = write_scene("obj",
                                       "# comment\n[[mesh]]\npath = \"tri.obj\"\n"
                                       "translate = [0, 0, 5]\n");
  const SceneFile sf = load(path);
  ASSERT_EQ(sf.soup.polygon_count(), 2u);
  expect_near(sf.soup.positions[2], {0, 0, 6});
  EXPECT_EQ(sf.soup.groups[sf.soup.group[0]], "A");
  EXPECT_EQ(sf.soup.groups[sf.soup.group[1]], "B");
  EXPECT_EQ(material_of(sf.soup, 0).name, "Red");
  expect_rgb(material_of(sf.soup, 0).albedo, Rgb(0.8f, 0.1f, 0.1f));
  EXPECT_EQ(material_of(sf.soup, 1).name, "Blue");
  EXPECT_FALSE(sf.camera.has_value());  // no [camera], no built-in
}

TEST(SceneFile, QuadLight) {
  const std::string path = write_scene("light",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "[[light]]\n"
                                       "type = \"quad\"\n"
                                       "corner = [1, 2, 3]\n"
                                       "u = [0, 0, 2]\n"
                                       "v = [3, 0, 0]\n"
                                       "radiance = [4, 5, 6]\n"
                                       "[[light]]\n"
                                       "corner = [0, 0, 0]\n"
                                       "u = [1, 0, 0]\n"
                                       "v = [0, 1, 0]\n"
                                       "radiance = 2.5\n");
  const SceneFile sf = load(path);
  ASSERT_EQ(sf.soup.polygon_count(), 4u);
  const size_t p = 2;
  ASSERT_EQ(sf.soup.offsets[p + 1] - sf.soup.offsets[p], 4u);
  expect_near(vertex(sf.soup, p, 0), {1, 2, 3});
  expect_near(vertex(sf.soup, p, 1), {1, 2, 5});
  expect_near(vertex(sf.soup, p, 2), {4, 2, 5});
  expect_near(vertex(sf.soup, p, 3), {4, 2, 3});
  // u x v = (0,0,2) x (3,0,0) = (0, 6, 0): area 6, facing +y.
  expect_near(newell_normal(sf.soup, p), {0, 6, 0});
  const Material& m = material_of(sf.soup, p);
  EXPECT_EQ(m.name, "light0");
  expect_rgb(m.emission, Rgb(4, 5, 6));
  expect_rgb(m.albedo, Rgb(0.f));
  EXPECT_EQ(sf.soup.groups[sf.soup.group[p]], "light0");
  EXPECT_EQ(material_of(sf.soup, 3).name, "light1");
  expect_rgb(material_of(sf.soup, 3).emission, Rgb(2.5f));
  EXPECT_EQ(sf.soup.groups[sf.soup.group[3]], "light1");
}

TEST(SceneFile, LightOnlyScene) {
  const SceneFile sf = load(write_file("lightonly.toml",
                                       "[[light]]\ncorner = [0, 0, 0]\nu = [1, 0, 0]\n"
                                       "v = [0, 1, 0]\nradiance = 1\n"));
  EXPECT_EQ(sf.soup.polygon_count(), 1u);
  EXPECT_EQ(sf.soup.positions.size(), 4u);
}

TEST(SceneFile, MaterialByString) {
  const std::string path = write_scene("matstr",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "material = \"white\"\n"
                                       "[materials.white]\n"
                                       "albedo = [0.7, 0.7, 0.7]\n");
  const SceneFile sf = load(path);
  ASSERT_EQ(sf.soup.polygon_count(), 2u);
  for (size_t p = 0; p < 2; ++p) {
    EXPECT_EQ(material_of(sf.soup, p).name, "white");
    expect_rgb(material_of(sf.soup, p).albedo, Rgb(0.7f));
    expect_rgb(material_of(sf.soup, p).emission, Rgb(0.f));
  }
  EXPECT_EQ(find_material(sf.soup, "Red"), nullptr);  // replaced, not kept
  EXPECT_EQ(sf.soup.groups[sf.soup.group[1]], "B");   // groups untouched
}

TEST(SceneFile, MaterialByStringTakesAnotherMeshsDefinition) {
  // Blue is defined by the second mesh only; the first mesh uses it.
  const std::string path = write_scene("matlater",
                                       "[[mesh]]\npath = \"quad.obj\"\n"
                                       "material = \"Blue\"\n"
                                       "[[mesh]]\npath = \"tri.obj\"\n");
  const SceneFile sf = load(path);
  ASSERT_EQ(sf.soup.polygon_count(), 3u);
  EXPECT_EQ(material_of(sf.soup, 0).name, "Blue");
  expect_rgb(material_of(sf.soup, 0).albedo, Rgb(0.1f, 0.1f, 0.8f));
  EXPECT_EQ(sf.soup.material[0], sf.soup.material[2]);
}

TEST(SceneFile, MaterialByTable) {
  const std::string path = write_scene("mattab",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "material = { Red = \"brick\" }\n");
  const SceneFile sf = load(path);
  ASSERT_EQ(sf.soup.polygon_count(), 2u);
  EXPECT_EQ(material_of(sf.soup, 0).name, "brick");
  expect_rgb(material_of(sf.soup, 0).albedo, Rgb(0.8f, 0.1f, 0.1f));  // keeps Red's Kd
  EXPECT_EQ(material_of(sf.soup, 1).name, "Blue");
  EXPECT_EQ(find_material(sf.soup, "Red"), nullptr);
}

TEST(SceneFile, MaterialByTableMergesSameTarget) {
  const std::string path = write_scene("mattab2",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "[mesh.material]\n"
                                       "Red = \"paint\"\n"
                                       "Blue = \"paint\"\n");
  const SceneFile sf = load(path);
  EXPECT_EQ(sf.soup.material[0], sf.soup.material[1]);
  EXPECT_EQ(material_of(sf.soup, 1).name, "paint");
}

TEST(SceneFile, MaterialsOverrideAcrossTwoMeshes) {
  const std::string path = write_scene("override",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "[[mesh]]\npath = \"quad.obj\"\n"
                                       "translate = [0, 0, -1]\n"
                                       "[materials.Red]\n"
                                       "albedo = 0.3\n"
                                       "emission = [1, 2, 3]\n"
                                       "[materials.Blue]\n"
                                       "emission = 0.5\n");
  std::vector<std::string> warnings;
  const SceneFile sf = load_scene_file(path, warnings);
  ASSERT_EQ(sf.soup.polygon_count(), 3u);
  // Polygon 0 (tri.obj) and polygon 2 (quad.obj) share the merged Red.
  EXPECT_EQ(sf.soup.material[0], sf.soup.material[2]);
  const Material& red = material_of(sf.soup, 2);
  EXPECT_EQ(red.name, "Red");
  expect_rgb(red.albedo, Rgb(0.3f));
  expect_rgb(red.emission, Rgb(1, 2, 3));
  const Material& blue = material_of(sf.soup, 1);
  expect_rgb(blue.albedo, Rgb(0.1f, 0.1f, 0.8f));  // only emission overridden
  expect_rgb(blue.emission, Rgb(0.5f));
  EXPECT_EQ(sf.soup.groups.size(), 3u);  // A, B, Q
  for (const std::string& w : warnings) EXPECT_EQ(w.find("not used"), std::string::npos) << w;
}

TEST(SceneFile, UnusedMaterialWarns) {
  const std::string path = write_scene("unused",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "[materials.Nope]\n"
                                       "albedo = 0.5\n");
  std::vector<std::string> warnings;
  load_scene_file(path, warnings);
  auto it = std::find_if(warnings.begin(), warnings.end(), [](const std::string& w) {
    return w.find("materials.Nope is not used") != std::string::npos;
  });
  ASSERT_NE(it, warnings.end());
  EXPECT_NE(it->find("scene.toml:3"), std::string::npos) << *it;
}

TEST(SceneFile, AlbedoAboveOneIsAccepted) {
  const std::string path = write_scene("bright",
                                       "[[mesh]]\npath = \"tri.obj\"\n"
                                       "[materials.Red]\nalbedo = 1.5\n");
  expect_rgb(material_of(load(path).soup, 0).albedo, Rgb(1.5f));
}

TEST(SceneFile, CameraParsed) {
  const std::string path = write_scene("camera",
                                       "[[mesh]]\nbuiltin = \"furnace\"\n"
                                       "[camera]\n"
                                       "eye = [1, 2, 3]\n"
                                       "look = [0, 0, 0]\n"
                                       "up = [0, 0, 1]\n"
                                       "fov_deg = 55\n");
  const SceneFile sf = load(path);
  ASSERT_TRUE(sf.camera.has_value());
  EXPECT_EQ(sf.camera->eye, (Vec3d{1, 2, 3}));
  EXPECT_EQ(sf.camera->look, (Vec3d{0, 0, 0}));
  EXPECT_EQ(sf.camera->up, (Vec3d{0, 0, 1}));
  EXPECT_EQ(sf.camera->fov_deg, 55);

  const SceneFile d = load(write_file("camdefault.toml",
                                      "[[light]]\ncorner = [0, 0, 0]\nu = [1, 0, 0]\n"
                                      "v = [0, 1, 0]\nradiance = 1\n"
                                      "[camera]\neye = [0, 0, 5]\nlook = [0, 0, 0]\n"));
  ASSERT_TRUE(d.camera.has_value());
  EXPECT_EQ(d.camera->up, (Vec3d{0, 1, 0}));
  EXPECT_EQ(d.camera->fov_deg, Camera{}.fov_deg);
}

TEST(SceneFile, CameraDefaultsToFirstBuiltin) {
  const BuiltinScene base = make_builtin("furnace");
  const SceneFile sf = load(write_scene("camb",
                                        "[[mesh]]\npath = \"tri.obj\"\n"
                                        "[[mesh]]\nbuiltin = \"furnace\"\n"));
  ASSERT_TRUE(sf.camera.has_value());
  EXPECT_EQ(sf.camera->eye, base.camera.eye);
  EXPECT_EQ(sf.camera->look, base.camera.look);
  EXPECT_EQ(sf.camera->up, base.camera.up);
  EXPECT_EQ(sf.camera->fov_deg, base.camera.fov_deg);

  // The built-in's camera moves with its mesh.
  const SceneFile moved = load(write_file("cammoved.toml",
                                          "[[mesh]]\nbuiltin = \"furnace\"\n"
                                          "translate = [10, 0, 0]\n"));
  ASSERT_TRUE(moved.camera.has_value());
  expect_near(moved.camera->eye, base.camera.eye + Vec3d{10, 0, 0});
  expect_near(moved.camera->look, base.camera.look + Vec3d{10, 0, 0});
}

// --- errors -----------------------------------------------------------------

// Loads `toml` (written as errors/<name>) and checks the InputError names the
// file, the line (none when 0) and `key`.
void expect_error(const std::string& name, const std::string& toml, int line,
                  const std::string& key) {
  SCOPED_TRACE(name + ":\n" + toml);
  write_assets("errors");
  const std::string file = write_file("errors/" + name, toml);
  try {
    load(file);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    const std::string where = line > 0 ? name + ":" + std::to_string(line) + ":" : name + ": ";
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

TEST(SceneFileErrors, Syntax) {
  expect_error("syntax.toml", "[[mesh]]\npath = \"tri.obj\"\nscale = = 2\n", 3, "");
  expect_error("syntax2.toml", "[[mesh]]\npath = \"tri.obj\n", 2, "");
  expect_error("dupkey.toml", "[[mesh]]\npath = \"tri.obj\"\npath = \"x.obj\"\n", 3, "path");
}

TEST(SceneFileErrors, UnknownKeys) {
  expect_error("top.toml", "[[mesh]]\npath = \"tri.obj\"\n[lights]\n", 3, "'lights'");
  expect_error("mesh.toml", "[[mesh]]\npath = \"tri.obj\"\nrotate = [0, 90, 0]\n", 3,
               "unknown key 'rotate' in [[mesh]] (known: path, builtin, translate, scale, "
               "rotate_deg, material)");
  expect_error("light.toml",
               "[[light]]\ncorner = [0, 0, 0]\nu = [1, 0, 0]\nv = [0, 1, 0]\n"
               "radiance = 1\npower = 3\n",
               6, "'power' in [[light]]");
  expect_error("mat.toml", "[[mesh]]\npath = \"tri.obj\"\n[materials.Red]\nkd = 0.5\n", 4,
               "'kd' in [materials.Red]");
  expect_error("cam.toml",
               "[[mesh]]\npath = \"tri.obj\"\n[camera]\neye = [0, 0, 1]\nlook = [0, 0, 0]\n"
               "fov = 40\n",
               6, "'fov' in [camera]");
}

TEST(SceneFileErrors, WrongTypes) {
  expect_error("t1.toml", "[[mesh]]\npath = \"tri.obj\"\ntranslate = [0, 0]\n", 3,
               "mesh.translate: expected an array of 3 numbers");
  expect_error("t2.toml", "[[mesh]]\npath = \"tri.obj\"\ntranslate = \"up\"\n", 3,
               "mesh.translate");
  expect_error("t3.toml", "[[mesh]]\npath = \"tri.obj\"\n\nrotate_deg = [0, true, 0]\n", 4,
               "mesh.rotate_deg");
  expect_error("t4.toml", "[[mesh]]\npath = \"tri.obj\"\nscale = \"big\"\n", 3, "mesh.scale");
  expect_error("t5.toml", "[[mesh]]\npath = 3\n", 2, "mesh.path");
  expect_error("t6.toml", "[[mesh]]\npath = \"tri.obj\"\nmaterial = 3\n", 3, "mesh.material");
  expect_error("t7.toml", "[[mesh]]\npath = \"tri.obj\"\nmaterial = { Red = 1 }\n", 3,
               "mesh.material.Red");
  expect_error("t8.toml", "[mesh]\npath = \"tri.obj\"\n", 1, "[[mesh]]");
  expect_error("t9.toml", "[[mesh]]\npath = \"tri.obj\"\n[materials]\nRed = 0.5\n", 4,
               "materials.Red");
  expect_error("t10.toml", "[[mesh]]\npath = \"tri.obj\"\n[materials.Red]\nalbedo = [1, 2]\n", 4,
               "materials.Red.albedo");
  expect_error("t11.toml", "camera = 3\n[[mesh]]\npath = \"tri.obj\"\n", 1, "camera");
}

TEST(SceneFileErrors, NonFinite) {
  expect_error("nan.toml", "[[mesh]]\npath = \"tri.obj\"\ntranslate = [nan, 0, 0]\n", 3,
               "mesh.translate");
  expect_error("inf.toml", "[[mesh]]\npath = \"tri.obj\"\nscale = inf\n", 3, "mesh.scale");
  expect_error("ninf.toml", "[[mesh]]\npath = \"tri.obj\"\n[materials.Red]\nalbedo = -inf\n", 4,
               "materials.Red.albedo");
  expect_error("lnan.toml",
               "[[light]]\ncorner = [0, 0, 0]\nu = [1, 0, 0]\nv = [0, 1, 0]\n"
               "radiance = [1, nan, 1]\n",
               5, "light.radiance");
  expect_error("cnan.toml",
               "[[mesh]]\npath = \"tri.obj\"\n[camera]\neye = [0, 0, +inf]\nlook = [0, 0, 0]\n", 4,
               "camera.eye");
  expect_error("big.toml", "[[mesh]]\npath = \"tri.obj\"\n[materials.Red]\nalbedo = 1e300\n", 4,
               "materials.Red.albedo");
}

// Found writing fuzz/scene_toml_fuzz's invariants: finite doubles beyond float range became
// infinite float positions in the mesh (every polygon degenerate, exit 0).
TEST(SceneFileErrors, BeyondFloatRange) {
  expect_error("scale.toml", "[[mesh]]\npath = \"tri.obj\"\nscale = 1e300\n", 1, "float range");
  expect_error("translate.toml", "\n[[mesh]]\npath = \"tri.obj\"\ntranslate = [0, -4e38, 0]\n", 2,
               "mesh.translate");
  expect_error("light.toml",
               "[[light]]\ncorner = [3e38, 0, 0]\nu = [3e38, 0, 0]\nv = [0, 1, 0]\nradiance = 1\n",
               1, "light: a vertex is not finite or outside float range");
}

TEST(SceneFileErrors, PathAndBuiltin) {
  expect_error("both.toml", "[[mesh]]\npath = \"tri.obj\"\nbuiltin = \"furnace\"\n", 3,
               "mesh.builtin");
  expect_error("neither.toml", "[[mesh]]\n\ntranslate = [0, 0, 0]\n", 1, "mesh.path");
  expect_error("badbuiltin.toml", "\n[[mesh]]\nbuiltin = \"nosuch\"\n", 3, "mesh.builtin");
  expect_error("badparam.toml", "[[mesh]]\nbuiltin = \"furnace:nosuch=1\"\n", 2, "mesh.builtin");
}

TEST(SceneFileErrors, Lights) {
  expect_error("ltype.toml",
               "[[light]]\ntype = \"sphere\"\ncorner = [0, 0, 0]\nu = [1, 0, 0]\n"
               "v = [0, 1, 0]\nradiance = 1\n",
               2, "light.type");
  expect_error("lzero.toml",
               "[[light]]\ncorner = [0, 0, 0]\nu = [1, 0, 0]\nv = [2, 0, 0]\nradiance = 1\n", 1,
               "light.u");
  expect_error("lzero2.toml",
               "[[light]]\ncorner = [0, 0, 0]\nu = [0, 0, 0]\nv = [0, 1, 0]\nradiance = 1\n", 1,
               "light.v");
  expect_error("lneg.toml",
               "[[light]]\ncorner = [0, 0, 0]\nu = [1, 0, 0]\nv = [0, 1, 0]\nradiance = -1\n", 5,
               "light.radiance");
  for (const char* key : {"corner", "u", "v", "radiance"}) {
    std::string text = "\n[[light]]\n";
    for (const char* k : {"corner", "u", "v", "radiance"})
      if (std::string(k) != key)
        text += std::string(k) + (std::string(k) == "radiance" ? " = 1\n" : " = [1, 0, 0]\n");
    expect_error(std::string("lmiss_") + key + ".toml", text, 2, std::string("light.") + key);
  }
}

TEST(SceneFileErrors, Materials) {
  expect_error("albneg.toml",
               "[[mesh]]\npath = \"tri.obj\"\n[materials.Red]\nalbedo = [0.5, -0.1, 0.5]\n", 4,
               "materials.Red.albedo");
  expect_error("emneg.toml",
               "[[mesh]]\npath = \"tri.obj\"\n[materials.Red]\nalbedo = 0.5\nemission = -2\n", 5,
               "materials.Red.emission");
  expect_error("matname.toml", "[[mesh]]\npath = \"tri.obj\"\n\nmaterial = \"nosuch\"\n", 4,
               "mesh.material");
  expect_error("rename.toml", "[[mesh]]\npath = \"tri.obj\"\nmaterial = { Green = \"x\" }\n", 3,
               "mesh.material");
  expect_error("noalbedo.toml",
               "[[mesh]]\npath = \"tri.obj\"\nmaterial = \"new\"\n[materials.new]\nemission = 1\n",
               4, "materials.new.albedo");
}

TEST(SceneFileErrors, Camera) {
  expect_error("noeye.toml", "[[mesh]]\npath = \"tri.obj\"\n[camera]\nlook = [0, 0, 0]\n", 3,
               "camera.eye");
  expect_error("nolook.toml", "[[mesh]]\npath = \"tri.obj\"\n[camera]\neye = [0, 0, 1]\n", 3,
               "camera.look");
  expect_error("fov.toml",
               "[[mesh]]\npath = \"tri.obj\"\n[camera]\neye = [0, 0, 1]\nlook = [0, 0, 0]\n"
               "fov_deg = 0\n",
               6, "camera.fov_deg");
}

TEST(SceneFileErrors, ZeroScale) {
  expect_error("scale0.toml", "[[mesh]]\npath = \"tri.obj\"\nscale = 0\n", 3, "mesh.scale");
  expect_error("scale0v.toml", "[[mesh]]\npath = \"tri.obj\"\nscale = [1, 0.0, 1]\n", 3,
               "mesh.scale");
}

TEST(SceneFileErrors, EmptyScene) {
  expect_error("empty.toml", "[camera]\neye = [0, 0, 1]\nlook = [0, 0, 0]\n", 0, "[[mesh]]");
}

TEST(SceneFileErrors, MissingFiles) {
  std::vector<std::string> warnings;
  const std::string missing = test::temp_dir() + "/no-such-scene.toml";
  try {
    load_scene_file(missing, warnings);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing + ": cannot open"), std::string::npos) << e.what();
  }
  // A missing OBJ is load_obj's error, which names the OBJ file.
  const std::string path = write_file("missingobj/scene.toml", "[[mesh]]\npath = \"gone.obj\"\n");
  try {
    load_scene_file(path, warnings);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gone.obj"), std::string::npos) << e.what();
  }
}

TEST(SceneFile, RealWallsWithCeilingLight) {
  PMLAB_REQUIRE_SHARED(dir);
  const std::string obj =
      dir + "/scenes/fireplace-room-shell/fireplace_grey_and_white_room-Walls_340074.obj";
  std::vector<std::string> obj_warnings;
  const PolygonSoup walls = load_obj(obj, obj_warnings);
  const std::string path = write_file("real/scene.toml",
                                      "[[mesh]]\n"
                                      "path = \"" +
                                          obj +
                                          "\"\n"
                                          "material = \"wall\"\n"
                                          "[materials.wall]\n"
                                          "albedo = 0.7\n"
                                          "[[light]]\n"
                                          "corner = [2, 2.4, -2]\n"
                                          "u = [1, 0, 0]\n"
                                          "v = [0, 0, 1]\n"
                                          "radiance = 10\n");
  std::vector<std::string> warnings;
  const SceneFile sf = load_scene_file(path, warnings);
  ASSERT_EQ(sf.soup.polygon_count(), walls.polygon_count() + 1);
  EXPECT_EQ(sf.soup.positions.size(), walls.positions.size() + 4);
  EXPECT_EQ(sf.soup.materials.size(), 2u);  // wall, light0
  expect_rgb(material_of(sf.soup, 0).albedo, Rgb(0.7f));
  // (1,0,0) x (0,0,1) = (0,-1,0): the ceiling light faces down.
  const Vec3d n = newell_normal(sf.soup, sf.soup.polygon_count() - 1);
  expect_near(n, {0, -1, 0});
  EXPECT_FALSE(sf.camera.has_value());
}

}  // namespace
}  // namespace pmlab
