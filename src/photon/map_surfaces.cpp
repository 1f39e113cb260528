#include "photon/map_surfaces.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>

#include "base/clipped_area.h"

namespace pmlab {

MapSurfaces::MapSurfaces(const Mesh& mesh, const EmbreeScene& scene, const PhotonMapSet& maps)
    : mesh_(mesh),
      scene_(scene),
      map_of_triangle_(mesh.triangles.size(), -1),
      triangle_area_(mesh.triangles.size()),
      normals_(mesh.normals.size()) {
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const uint32_t polygon = mesh.triangle_polygon[t];
    if (polygon < maps.map_of_polygon().size()) map_of_triangle_[t] = maps.map_of(polygon);
    const auto& v = mesh.triangles[t];
    const Vec3d a(mesh.positions[v[0]]), b(mesh.positions[v[1]]), c(mesh.positions[v[2]]);
    triangle_area_[t] = 0.5 * length(cross(b - a, c - a));
  }
  for (size_t p = 0; p < normals_.size(); ++p) normals_[p] = Vec3f(mesh.normals[p]);
  // A counting sort of the triangles by map, in triangle order within each.
  first_.assign(maps.maps() + 2, 0);
  for (int32_t m : map_of_triangle_)
    if (m >= 0) ++first_[size_t(m) + 2];
  for (size_t m = 2; m < first_.size(); ++m) first_[m] += first_[m - 1];
  triangles_.resize(first_.back());
  centre_.resize(mesh.triangles.size()), radius_.resize(mesh.triangles.size());
  for (uint32_t t = 0; t < map_of_triangle_.size(); ++t) {
    if (map_of_triangle_[t] >= 0) triangles_[first_[size_t(map_of_triangle_[t]) + 1]++] = t;
    const auto& v = mesh.triangles[t];
    const Vec3d a(mesh.positions[v[0]]), b(mesh.positions[v[1]]), c(mesh.positions[v[2]]);
    centre_[t] = (a + b + c) / 3.0;
    radius_[t] = std::sqrt(std::max({length_squared(a - centre_[t]), length_squared(b - centre_[t]),
                                     length_squared(c - centre_[t])}));
  }
  first_.pop_back();
}

namespace {

struct AreaQuery {
  const Mesh* mesh;
  const int32_t* map_of_triangle;
  const double* triangle_area;
  const Vec3f* normals;
  int map;
  const SurfaceFilter* filter;
  Vec3d x, n;
  double r;
  double sum = 0;
};

// Adds triangle t of the query's map.
void add(AreaQuery& q, uint32_t t) {
  const uint32_t polygon = q.mesh->triangle_polygon[t];
  if (q.filter && dot(q.normals[polygon], q.filter->normal) < q.filter->normal_cos) return;
  const auto& v = q.mesh->triangles[t];
  const Vec3d a(q.mesh->positions[v[0]]), b(q.mesh->positions[v[1]]), c(q.mesh->positions[v[2]]);
  // A triangle wholly inside the ball (and the slab: both are convex) adds
  // its whole area: most of a large ball's triangles, on a finely meshed
  // surface, and the clipped area costs ~250 ns.
  const double r2 = q.r * q.r;
  bool inside = length_squared(a - q.x) <= r2 && length_squared(b - q.x) <= r2 &&
                length_squared(c - q.x) <= r2;
  if (inside && q.filter) {
    const double h = q.filter->half_width;
    inside = std::fabs(dot(q.n, a - q.x)) <= h && std::fabs(dot(q.n, b - q.x)) <= h &&
             std::fabs(dot(q.n, c - q.x)) <= h;
  }
  if (inside) {
    q.sum += q.triangle_area[t];
    return;
  }
  q.sum += q.filter ? triangle_ball_slab_area(a, b, c, q.x, q.r, q.n, q.filter->half_width)
                    : triangle_ball_area(a, b, c, q.x, q.r);
}

// Embree calls this for every triangle whose bounds meet the ball; it never
// shrinks the ball (returns false).
bool add_triangle(RTCPointQueryFunctionArguments* args) {
  auto& q = *static_cast<AreaQuery*>(args->userPtr);
  if (q.map_of_triangle[args->primID] == q.map) add(q, args->primID);
  return false;
}

// Up to this many triangles a map is searched by a loop: Embree's point
// query costs microseconds on a finely meshed scene's BVH (Sponza's maps
// hold 49 triangles on average, its scene 66k).
constexpr uint32_t kLoopTriangles = 64;

}  // namespace

double MapSurfaces::area(const Vec3f& x, float r, int map, const SurfaceFilter* filter) const {
  AreaQuery q{
      &mesh_,
      map_of_triangle_.data(),
      triangle_area_.data(),
      normals_.data(),
      map,
      filter,
      Vec3d(x),
      filter ? normalize(Vec3d(filter->normal)) : Vec3d(),  // clipped_area wants it unit in double
      double(r)};
  if (map < 0 || size_t(map) + 1 >= first_.size()) return 0;
  const uint32_t begin = first_[size_t(map)], end = first_[size_t(map) + 1];
  if (end - begin <= kLoopTriangles) {
    for (uint32_t i = begin; i < end; ++i) {
      const uint32_t t = triangles_[i];
      const double reach = q.r + radius_[t];
      if (length_squared(centre_[t] - q.x) <= reach * reach) add(q, t);
    }
    return q.sum;
  }
  RTCPointQuery query;
  query.x = x.x, query.y = x.y, query.z = x.z;
  query.radius = r * (1 + 1e-6f), query.time = 0;  // a touching triangle adds ~0: never miss one
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene_.handle(), &query, &context, add_triangle, &q);
  return q.sum;
}

}  // namespace pmlab
