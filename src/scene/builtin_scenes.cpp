// Built-in scenes, generated in code so that every study runs without data
// files. All polygons are quads except the room's holed ceiling and the
// terrain's triangles. Every polygon's Newell normal (counter-clockwise seen
// from the front) points to the side light comes from: into the room or box
// on walls, floors and ceilings, away from blocks and boxes, up on the
// terrain, down on lights. Polygons that meet edge to edge share vertex ids.
//
// POLYGON ORDER (the face index of query and output files)
//
// cornell (16 polygons, millimetres, the Cornell "Cornell Box Data"):
//    0 floor            white, y = 0
//    1 ceiling          white, y = 548.8
//    2 back_wall        white, z = 559.2
//    3 green_wall       green, x = 0 (on the camera's right)
//    4 red_wall         red, x ~ 552.8..556 (on the camera's left)
//    5 short_block      white, top (y = 165)
//    6- 9 short_block   white, sides over the top edges (130,65)-(82,225),
//                       (82,225)-(240,272), (240,272)-(290,114), (290,114)-(130,65)
//   10 tall_block       white, top (y = 330)
//   11-14 tall_block    white, sides over the top edges (423,247)-(265,296),
//                       (265,296)-(314,456), (314,456)-(472,406), (472,406)-(423,247)
//   15 light            light, 130 x 105 mm at y = 548.0, facing down
//
// room (44 polygons, metres; a closed 6 x 3 x 5 room, x in [0,6], y in [0,3],
// z in [0,5], like the interior of the paper's Figure 3):
//    0 floor            y = 0
//    1 ceiling          y = 3, one polygon with a 1 x 1 hole (the light) joined
//                       to its outer boundary by a bridge edge: 10 ring vertices
//    2 back_wall        z = 5
//    3 front_wall       z = 0 (behind the camera)
//    4 left_wall        x = 0, red
//    5 right_wall       x = 6, blue
//    6-10 crate         bottomless box, 0.8 x 0.8 x 0.8, rotated 20 deg: top, 4 sides
//   11-15 cabinet       bottomless box, 0.8 x 1.8 x 0.5 by the back wall: top, 4 sides
//   16-20 stool         bottomless box, 0.5 x 0.45 x 0.5, rotated -35 deg: top, 4 sides
//   21-26 table_top     closed slab, 1.4 x 0.05 x 0.8, rotated 10 deg: top, 4 sides, bottom
//   27-42 table_leg     4 legs (0.06 x 0.70 x 0.06), 4 sides each, open at both ends
//   43 light            fills the ceiling's hole, x in [2.5,3.5], z in [2,3], facing down
//
// furnace (6 polygons; the cube [-0.5,0.5]^3, one material):
//    0 x_min  1 x_max  2 y_min  3 y_max  4 z_min  5 z_max
//
// terrain (2 n^2 + 6 polygons, metres; a fractal heightfield over x, z in
// [-5, 5] inside a closed box, the paper's bad case of many small, sharply
// angled triangles; all terrain polygons are triangles):
//    0 .. 2n^2-1    terrain   cell (i, j), i along x and j along z, row by row
//                             (polygon 2 (j n + i) and 2 (j n + i) + 1): the
//                             triangles (v00, v01, v11) and (v00, v11, v10),
//                             v_ab the grid vertex (i + a, j + b), facing up
//    2n^2 + 0..3    walls     x = -5, x = 5, z = -5, z = 5, facing in, from 1 m
//                             below the lowest point to the ceiling
//    2n^2 + 4       ceiling   4 m above the highest point, facing down
//    2n^2 + 5       light     2 x 2 m, x, z in [-1, 1], 1 cm below the ceiling,
//                             facing down
//
// Sides of a block or box over its top ring t0..t3 (counter-clockwise seen
// from above) come in the order of the edges t0-t1, t1-t2, t2-t3, t3-t0.
//
// PARAMETERS AND LIGHTS
//
// cornell:le=S  scales the light's radiance (17, 12, 4) (default 1, S >= 0).
//   Albedos are McGuire's CornellBox-Original values; the light quad has his
//   albedo 0.78 too. Power = pi * A * Le = pi * 13650 mm^2 * (17, 12, 4) * S.
// room:le=S     scales the light's radiance (10, 10, 10) (default 1, S >= 0):
//   power = pi * 1 m^2 * 10 = 31.4 W per channel, giving a direct irradiance
//   of about 1.1 W/m^2 on the floor below. The light's albedo is 0.78.
// furnace:le=L,rho=R  every face emits grey radiance L (default 1, L >= 0) and
//   reflects with grey albedo R (default 0.5, 0 <= R < 1). The exact answer:
//   radiance L / (1 - R) everywhere, so irradiance pi L / (1 - R), of which
//   the indirect part (light after at least one bounce) is pi L R / (1 - R);
//   the emitted power is 6 pi L and the stored indirect powers sum to
//   6 pi L R / (1 - R). R = 1 would never converge.
// terrain:n=N,rough=R,seed=S,le=L  a midpoint-displacement (diamond-square)
//   heightfield of N x N cells (N a power of 2, 1..1024, default 64). The
//   corners start at height 0; each step displaces the new midpoints by a
//   uniform random amount in [-a, a] (Rng(seed, 0)), a = 2 m at the first
//   step and times R (0 < R <= 1, default 0.6) at each next one: larger R is
//   rougher. S (default 1, >= 0) picks the terrain. Terrain albedo 0.5,
//   walls and ceiling 0.6, the light radiance 10 L (default 1, L >= 0, power
//   pi * 4 m^2 * 10 L per channel) and albedo 0.78.
#include "scene/builtin_scenes.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "base/rng.h"
#include "base/spec.h"

namespace pmlab {

namespace {

constexpr double kPi = 3.14159265358979323846;

Material make_material(const std::string& name, Rgb albedo, Rgb emission = {}) {
  Material m;
  m.name = name;
  m.albedo = albedo;
  m.emission = emission;
  return m;
}

// Adds a material (the first definition of a name wins, as in PolygonSoup).
uint32_t add_material(PolygonSoup& soup, const Material& m) {
  size_t before = soup.materials.size();
  uint32_t id = soup.material_id(m.name);
  if (soup.materials.size() > before) soup.materials[id] = m;
  return id;
}

std::vector<uint32_t> add_vertices(PolygonSoup& soup, const std::vector<Vec3d>& points) {
  std::vector<uint32_t> ids;
  for (const Vec3d& p : points) ids.push_back(soup.add_vertex(p));
  return ids;
}

// The sides of a prism between a bottom ring and a top ring of equal length,
// the top counter-clockwise seen from above: side i runs over the top edge
// t_i - t_{i+1} and faces outward. The top and, when asked, the bottom (the
// reversed bottom ring, facing down) close it.
void add_prism(PolygonSoup& soup, const std::vector<uint32_t>& bottom,
               const std::vector<uint32_t>& top, bool with_top, bool with_bottom, uint32_t material,
               uint32_t group) {
  if (with_top) soup.add_polygon(top, material, group);
  size_t n = top.size();
  for (size_t i = 0; i < n; ++i) {
    size_t j = (i + 1) % n;
    soup.add_polygon({bottom[i], bottom[j], top[j], top[i]}, material, group);
  }
  if (with_bottom)
    soup.add_polygon(std::vector<uint32_t>(bottom.rbegin(), bottom.rend()), material, group);
}

// The ring of a w x d rectangle centred at (cx, cz), rotated by deg about +y,
// at height y, counter-clockwise seen from above.
std::vector<Vec3d> rectangle(double cx, double cz, double w, double d, double deg, double y) {
  double a = deg * kPi / 180, c = std::cos(a), s = std::sin(a);
  // Corners (x, z) in the order that winds counter-clockwise seen from above
  // with the right-hand rule about +y: -x-z, -x+z, +x+z, +x-z.
  const double local[4][2] = {{-w / 2, -d / 2}, {-w / 2, d / 2}, {w / 2, d / 2}, {w / 2, -d / 2}};
  std::vector<Vec3d> ring;
  for (auto& p : local) ring.push_back({cx + c * p[0] + s * p[1], y, cz - s * p[0] + c * p[1]});
  return ring;
}

std::vector<Vec3d> at_height(std::vector<Vec3d> ring, double y) {
  for (Vec3d& p : ring) p.y = y;
  return ring;
}

// A box standing on the floor: footprint rectangle, height h.
void add_floor_box(PolygonSoup& soup, const std::string& group, uint32_t material, double cx,
                   double cz, double w, double d, double h, double deg) {
  std::vector<Vec3d> base = rectangle(cx, cz, w, d, deg, 0);
  std::vector<uint32_t> bottom = add_vertices(soup, base);
  std::vector<uint32_t> top = add_vertices(soup, at_height(base, h));
  add_prism(soup, bottom, top, true, false, material, soup.group_id(group));
}

double scale_parameter(SpecReader& reader, const std::string& text) {
  double le = reader.number("le", 1);
  if (le < 0) throw UsageError("'" + text + "': le must be >= 0 (a radiance scale)");
  return le;
}

BuiltinScene make_cornell(SpecReader& reader, const std::string& text) {
  double le = scale_parameter(reader, text);
  reader.finish();

  BuiltinScene scene;
  PolygonSoup& soup = scene.soup;
  const Rgb white_albedo(0.725f, 0.71f, 0.68f);
  uint32_t white = add_material(soup, make_material("white", white_albedo));
  uint32_t red = add_material(soup, make_material("red", Rgb(0.63f, 0.065f, 0.05f)));
  uint32_t green = add_material(soup, make_material("green", Rgb(0.14f, 0.45f, 0.091f)));
  uint32_t light = add_material(
      soup, make_material("light", Rgb(0.78f), Rgb(float(17 * le), float(12 * le), float(4 * le))));

  // The eight corners of the (slightly irregular) measured shell.
  std::vector<uint32_t> c = add_vertices(soup, {
                                                   {552.8, 0, 0},        // 0 floor, front left
                                                   {0, 0, 0},            // 1 floor, front right
                                                   {0, 0, 559.2},        // 2 floor, back right
                                                   {549.6, 0, 559.2},    // 3 floor, back left
                                                   {556, 548.8, 0},      // 4 ceiling, front left
                                                   {0, 548.8, 0},        // 5 ceiling, front right
                                                   {0, 548.8, 559.2},    // 6 ceiling, back right
                                                   {556, 548.8, 559.2},  // 7 ceiling, back left
                                               });
  soup.add_polygon({c[0], c[1], c[2], c[3]}, white, soup.group_id("floor"));
  soup.add_polygon({c[4], c[7], c[6], c[5]}, white, soup.group_id("ceiling"));
  soup.add_polygon({c[3], c[2], c[6], c[7]}, white, soup.group_id("back_wall"));
  soup.add_polygon({c[2], c[1], c[5], c[6]}, green, soup.group_id("green_wall"));
  soup.add_polygon({c[0], c[3], c[7], c[4]}, red, soup.group_id("red_wall"));

  // The blocks' tops, counter-clockwise seen from above, as published.
  const std::vector<Vec3d> short_top = {
      {130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}};
  const std::vector<Vec3d> tall_top = {
      {423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}};
  for (auto& [name, ring] :
       {std::pair{"short_block", short_top}, std::pair{"tall_block", tall_top}}) {
    std::vector<uint32_t> bottom = add_vertices(soup, at_height(ring, 0));
    std::vector<uint32_t> top = add_vertices(soup, ring);
    add_prism(soup, bottom, top, true, false, white, soup.group_id(name));
  }

  // 0.8 mm below the ceiling, as in the tinyobjloader / Embree copy, so that it
  // does not coincide with the ceiling.
  std::vector<uint32_t> l =
      add_vertices(soup, {{343, 548, 227}, {343, 548, 332}, {213, 548, 332}, {213, 548, 227}});
  soup.add_polygon(l, light, soup.group_id("light"));

  // The camera of the published data: 35 mm focal length, 25 mm film.
  scene.camera.eye = {278, 273, -800};
  scene.camera.look = {278, 273, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_deg = 2 * std::atan(12.5 / 35) * 180 / kPi;  // 39.3
  return scene;
}

BuiltinScene make_room(SpecReader& reader, const std::string& text) {
  double le = scale_parameter(reader, text);
  reader.finish();

  BuiltinScene scene;
  PolygonSoup& soup = scene.soup;
  const double X = 6, Y = 3, Z = 5;

  uint32_t white = add_material(soup, make_material("wall_white", Rgb(0.7f, 0.7f, 0.68f)));
  uint32_t ceiling_white = add_material(soup, make_material("ceiling_white", Rgb(0.8f)));
  uint32_t red = add_material(soup, make_material("wall_red", Rgb(0.75f, 0.3f, 0.25f)));
  uint32_t blue = add_material(soup, make_material("wall_blue", Rgb(0.25f, 0.35f, 0.75f)));
  uint32_t floor = add_material(soup, make_material("floor_wood", Rgb(0.5f, 0.42f, 0.33f)));
  uint32_t grey = add_material(soup, make_material("box_grey", Rgb(0.6f)));
  uint32_t green = add_material(soup, make_material("box_green", Rgb(0.3f, 0.55f, 0.3f)));
  uint32_t yellow = add_material(soup, make_material("box_yellow", Rgb(0.7f, 0.6f, 0.25f)));
  uint32_t wood = add_material(soup, make_material("table_wood", Rgb(0.45f, 0.3f, 0.2f)));
  uint32_t light = add_material(soup, make_material("light", Rgb(0.78f), Rgb(float(10 * le))));

  // Corner k has x high if k & 1, y high if k & 2, z high if k & 4.
  std::vector<uint32_t> c;
  for (int k = 0; k < 8; ++k)
    c.push_back(soup.add_vertex({k & 1 ? X : 0, k & 2 ? Y : 0, k & 4 ? Z : 0}));
  // The light's corners, counter-clockwise seen from below (facing down).
  std::vector<uint32_t> h =
      add_vertices(soup, {{2.5, Y, 2}, {3.5, Y, 2}, {3.5, Y, 3}, {2.5, Y, 3}});

  soup.add_polygon({c[0], c[4], c[5], c[1]}, floor, soup.group_id("floor"));
  // The outer ring counter-clockwise seen from below, the bridge from corner 2
  // to the nearest hole corner, the hole the other way round, back along the
  // bridge. The bridge stays in the solid part: it leaves the hole at a corner.
  soup.add_polygon({c[2], c[3], c[7], c[6], c[2], h[0], h[3], h[2], h[1], h[0]}, ceiling_white,
                   soup.group_id("ceiling"));
  soup.add_polygon({c[4], c[6], c[7], c[5]}, white, soup.group_id("back_wall"));
  soup.add_polygon({c[0], c[1], c[3], c[2]}, white, soup.group_id("front_wall"));
  soup.add_polygon({c[0], c[2], c[6], c[4]}, red, soup.group_id("left_wall"));
  soup.add_polygon({c[1], c[5], c[7], c[3]}, blue, soup.group_id("right_wall"));

  add_floor_box(soup, "crate", grey, 1.3, 3.6, 0.8, 0.8, 0.8, 20);
  add_floor_box(soup, "cabinet", green, 4.9, 4.6, 0.8, 0.5, 1.8, 0);
  add_floor_box(soup, "stool", yellow, 4.4, 1.8, 0.5, 0.5, 0.45, -35);

  // A table: a closed slab on four legs that stop at its underside.
  const double tx = 2.8, tz = 2.6, tw = 1.4, td = 0.8, ta = 10, top_y = 0.75, slab = 0.05;
  const double under = top_y - slab, leg = 0.06, inset = 0.05;
  std::vector<Vec3d> slab_ring = rectangle(tx, tz, tw, td, ta, under);
  std::vector<uint32_t> slab_bottom = add_vertices(soup, slab_ring);
  std::vector<uint32_t> slab_top = add_vertices(soup, at_height(slab_ring, top_y));
  add_prism(soup, slab_bottom, slab_top, true, true, wood, soup.group_id("table_top"));
  // Leg centres: the slab's corners moved in along both of its axes.
  std::vector<Vec3d> legs = rectangle(tx, tz, tw - 2 * inset - leg, td - 2 * inset - leg, ta, 0);
  uint32_t leg_group = soup.group_id("table_leg");
  for (const Vec3d& p : legs) {
    std::vector<Vec3d> base = rectangle(p.x, p.z, leg, leg, ta, 0);
    std::vector<uint32_t> bottom = add_vertices(soup, base);
    std::vector<uint32_t> top = add_vertices(soup, at_height(base, under));
    add_prism(soup, bottom, top, false, false, wood, leg_group);
  }

  soup.add_polygon(h, light, soup.group_id("light"));

  // Standing by the front wall, looking at the back of the room.
  scene.camera.eye = {3, 1.6, 0.4};
  scene.camera.look = {3, 1.0, 4.0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_deg = 60;
  return scene;
}

BuiltinScene make_furnace(SpecReader& reader, const std::string& text) {
  double le = reader.number("le", 1);
  double rho = reader.number("rho", 0.5);
  reader.finish();
  if (le < 0) throw UsageError("'" + text + "': le must be >= 0 (the emitted radiance)");
  if (rho < 0 || rho >= 1)
    throw UsageError("'" + text + "': rho must be in [0, 1) (the albedo; at rho >= 1 the " +
                     "radiance Le / (1 - rho) diverges)");

  BuiltinScene scene;
  PolygonSoup& soup = scene.soup;
  uint32_t m = add_material(soup, make_material("furnace", Rgb(float(rho)), Rgb(float(le))));
  std::vector<uint32_t> c;
  for (int k = 0; k < 8; ++k)
    c.push_back(soup.add_vertex({k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5}));
  // Same corner numbering and inward winding as the room's shell.
  soup.add_polygon({c[0], c[2], c[6], c[4]}, m, soup.group_id("x_min"));
  soup.add_polygon({c[1], c[5], c[7], c[3]}, m, soup.group_id("x_max"));
  soup.add_polygon({c[0], c[4], c[5], c[1]}, m, soup.group_id("y_min"));
  soup.add_polygon({c[2], c[3], c[7], c[6]}, m, soup.group_id("y_max"));
  soup.add_polygon({c[0], c[1], c[3], c[2]}, m, soup.group_id("z_min"));
  soup.add_polygon({c[4], c[6], c[7], c[5]}, m, soup.group_id("z_max"));

  scene.camera.eye = {0, 0, 0.4};
  scene.camera.look = {0, 0, -0.5};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_deg = 90;
  return scene;
}

// Diamond-square heights on an (n + 1) x (n + 1) grid, index j (n + 1) + i.
std::vector<double> terrain_heights(long n, double rough, uint64_t seed) {
  const long m = n + 1;
  std::vector<double> h(size_t(m * m), 0.0);
  Rng rng(seed, 0);
  auto at = [&](long i, long j) -> double& { return h[size_t(j * m + i)]; };
  auto displace = [&](double a) { return a * (2 * double(rng.uniform()) - 1); };
  double a = 2;
  for (long step = n; step > 1; step /= 2, a *= rough) {
    const long half = step / 2;
    for (long j = half; j < n; j += step)  // diamond: the squares' centres
      for (long i = half; i < n; i += step)
        at(i, j) = (at(i - half, j - half) + at(i + half, j - half) + at(i - half, j + half) +
                    at(i + half, j + half)) /
                       4 +
                   displace(a);
    for (long j = 0; j <= n; j += half)  // square: the edges' midpoints
      for (long i = (j / half) % 2 == 0 ? half : 0; i <= n; i += step) {
        double sum = 0;
        int count = 0;
        if (i >= half) sum += at(i - half, j), ++count;
        if (i + half <= n) sum += at(i + half, j), ++count;
        if (j >= half) sum += at(i, j - half), ++count;
        if (j + half <= n) sum += at(i, j + half), ++count;
        at(i, j) = sum / count + displace(a);
      }
  }
  return h;
}

BuiltinScene make_terrain(SpecReader& reader, const std::string& text) {
  const long n = reader.integer("n", 64);
  const double rough = reader.number("rough", 0.6);
  const uint64_t seed = reader.unsigned_integer("seed", 1);  // as every seed: 0..2^64-1
  double le = scale_parameter(reader, text);
  reader.finish();
  if (n < 1 || n > 1024 || (n & (n - 1)) != 0)
    throw UsageError("'" + text + "': n must be a power of 2 in 1..1024 (cells per side)");
  if (!(rough > 0 && rough <= 1))
    throw UsageError("'" + text +
                     "': rough must be in (0, 1] (the displacement's factor per step)");

  BuiltinScene scene;
  PolygonSoup& soup = scene.soup;
  uint32_t ground = add_material(soup, make_material("terrain", Rgb(0.5f)));
  uint32_t wall = add_material(soup, make_material("wall", Rgb(0.6f)));
  uint32_t light = add_material(soup, make_material("light", Rgb(0.78f), Rgb(float(10 * le))));

  const double half_size = 5;
  std::vector<double> h = terrain_heights(n, rough, seed);
  const double lo = *std::min_element(h.begin(), h.end()) - 1;
  const double hi = *std::max_element(h.begin(), h.end()) + 4;
  std::vector<uint32_t> v;
  for (long j = 0; j <= n; ++j)
    for (long i = 0; i <= n; ++i)
      v.push_back(soup.add_vertex({-half_size + 2 * half_size * double(i) / double(n),
                                   h[size_t(j * (n + 1) + i)],
                                   -half_size + 2 * half_size * double(j) / double(n)}));
  uint32_t g = soup.group_id("terrain");
  for (long j = 0; j < n; ++j)
    for (long i = 0; i < n; ++i) {
      auto id = [&](long a, long b) { return v[size_t((j + b) * (n + 1) + i + a)]; };
      soup.add_polygon({id(0, 0), id(0, 1), id(1, 1)}, ground, g);
      soup.add_polygon({id(0, 0), id(1, 1), id(1, 0)}, ground, g);
    }

  // The box's corners: k has x high if k & 1, y high if k & 2, z high if k & 4.
  std::vector<uint32_t> c;
  for (int k = 0; k < 8; ++k)
    c.push_back(soup.add_vertex(
        {k & 1 ? half_size : -half_size, k & 2 ? hi : lo, k & 4 ? half_size : -half_size}));
  // The room's winding (make_room), without its floor.
  soup.add_polygon({c[0], c[2], c[6], c[4]}, wall, soup.group_id("wall_x_min"));
  soup.add_polygon({c[1], c[5], c[7], c[3]}, wall, soup.group_id("wall_x_max"));
  soup.add_polygon({c[0], c[1], c[3], c[2]}, wall, soup.group_id("wall_z_min"));
  soup.add_polygon({c[4], c[6], c[7], c[5]}, wall, soup.group_id("wall_z_max"));
  soup.add_polygon({c[2], c[3], c[7], c[6]}, wall, soup.group_id("ceiling"));
  const double y = hi - 0.01;
  std::vector<uint32_t> l = add_vertices(soup, {{-1, y, -1}, {1, y, -1}, {1, y, 1}, {-1, y, 1}});
  soup.add_polygon(l, light, soup.group_id("light"));

  scene.camera.eye = {0, hi - 1, -4.5};
  scene.camera.look = {0, (lo + hi) / 2 - 1, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_deg = 70;
  return scene;
}

}  // namespace

const std::vector<std::string>& builtin_names() {
  static const std::vector<std::string> names = {"cornell", "room", "furnace", "terrain"};
  return names;
}

bool is_builtin(const std::string& spec) {
  std::string name = spec.substr(0, spec.find(':'));
  for (const std::string& n : builtin_names())
    if (n == name) return true;
  return false;
}

BuiltinScene make_builtin(const std::string& text) {
  SpecReader reader(parse_spec(text));
  if (reader.name() == "cornell") return make_cornell(reader, text);
  if (reader.name() == "room") return make_room(reader, text);
  if (reader.name() == "furnace") return make_furnace(reader, text);
  if (reader.name() == "terrain") return make_terrain(reader, text);
  std::string list;
  for (const std::string& n : builtin_names()) list += (list.empty() ? "" : ", ") + n;
  throw UsageError("'" + text + "': unknown built-in scene '" + reader.name() +
                   "' (built-ins: " + list + ")");
}

}  // namespace pmlab
