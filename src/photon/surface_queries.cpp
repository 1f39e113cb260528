#include "photon/surface_queries.h"

#include <algorithm>
#include <cmath>

#include "base/csv.h"
#include "base/error.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "scene/surface_area.h"

namespace pmlab {

namespace {

// Ericson, Real-Time Collision Detection, 5.1.5: the closest point of the
// triangle abc to p.
Vec3d closest_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  Vec3d ab = b - a, ac = c - a, ap = p - a;
  double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  Vec3d bp = p - b;
  double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  Vec3d cp = p - c;
  double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

double distance_to_polygon(const Mesh& mesh, uint32_t polygon, const Vec3d& p) {
  // Triangles come in polygon order (build_mesh): find the polygon's run.
  auto range =
      std::equal_range(mesh.triangle_polygon.begin(), mesh.triangle_polygon.end(), polygon);
  double best = INFINITY;
  for (auto it = range.first; it != range.second; ++it) {
    const auto& t = mesh.triangles[size_t(it - mesh.triangle_polygon.begin())];
    Vec3d a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    best = std::min(best, length(p - closest_on_triangle(p, a, b, c)));
  }
  return best;
}

SurfaceQueryFile read_surface_queries(const std::string& path, const Mesh& mesh,
                                      const EmbreeScene& scene,
                                      const std::vector<std::string>& output_columns) {
  CsvReader csv(path);
  SurfaceQueryFile f;
  f.columns = csv.columns();
  for (const std::string& c : f.columns)
    if (std::find(output_columns.begin(), output_columns.end(), c) != output_columns.end()) {
      std::string list;
      for (const std::string& o : output_columns) list += (list.empty() ? "" : ",") + o;
      throw InputError(located(path, csv.line(),
                               "column '" + c + "' has the name of an output column (" + list +
                                   "): the output would hold two; rename or drop it"));
    }
  const size_t x = csv.column("x"), y = csv.column("y"), z = csv.column("z");
  const size_t nx = csv.column("nx"), ny = csv.column("ny"), nz = csv.column("nz");
  f.face_column = csv.column("face");
  const double tol = kQueryTolerance * length(mesh.bbox_max - mesh.bbox_min);
  const long polygons = long(mesh.polygon_count());
  auto fail = [&](const std::string& what) { throw InputError(located(path, csv.line(), what)); };

  while (csv.next()) {
    // World to the mesh's frame in double, then to float.
    Vec3d p = Vec3d(csv.number(x), csv.number(y), csv.number(z)) - mesh.offset;
    // Embree aborts on a ray from beyond its range (found by
    // fuzz/reference_csv_fuzz, first for infinite floats, then for 4e18).
    if (!within_range(p, kSceneRange)) fail(beyond_range("the position (x, y, z)", kSceneRange));
    Vec3d n(csv.number(nx), csv.number(ny), csv.number(nz));
    double len = length(n);
    if (!(len > 0) || !std::isfinite(len)) fail("the normal (nx, ny, nz) is zero or not finite");
    n = n / len;
    long face = csv.integer(f.face_column);
    if (face == -1) {
      Vec3f from(p + n * tol);
      auto hit = scene.intersect(from, Vec3f(-n), 0, float(2 * tol));
      if (!hit)
        fail("face -1: no polygon within " + std::to_string(tol) + " of the point along -n");
      face = long(hit->polygon);
    } else if (face < 0 || face >= polygons) {
      fail("face " + std::to_string(face) + " is not a polygon of the scene (0.." +
           std::to_string(polygons - 1) + ", or -1 to find it)");
    } else if (mesh.degenerate[size_t(face)]) {
      fail("face " + std::to_string(face) + " is a degenerate polygon");
    } else {
      double d = distance_to_polygon(mesh, uint32_t(face), p);
      if (!(d <= tol))
        fail("the point lies " + std::to_string(d) + " from face " + std::to_string(face) +
             " (tolerance " + std::to_string(tol) + ")");
    }
    std::vector<std::string> row;
    for (size_t c = 0; c < f.columns.size(); ++c) row.push_back(csv.text(c));
    row[f.face_column] = std::to_string(face);
    f.rows.push_back(std::move(row));
    f.queries.push_back({Vec3f(p), Vec3f(n), uint32_t(face)});
  }
  if (f.queries.empty()) throw InputError(path + ": no query rows");
  return f;
}

std::vector<SurfaceQuery> sample_surface_queries(const Mesh& mesh, size_t n, uint64_t seed) {
  const SurfaceArea area = surface_area(mesh);
  Rng rng(seed, 0);
  std::vector<SurfaceQuery> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t t = area.triangle_at(double(rng.uniform()) * area.total());
    const auto& tr = mesh.triangles[t];
    const uint32_t poly = mesh.triangle_polygon[t];
    const Vec3f p = uniform_on_triangle(mesh.positions[tr[0]], mesh.positions[tr[1]],
                                        mesh.positions[tr[2]], rng);
    out.push_back({p, Vec3f(mesh.normals[poly]), poly});
  }
  return out;
}

}  // namespace pmlab
