#include "photon/map_surfaces.h"

#include <embree3/rtcore.h>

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

// Embree calls this for every triangle whose bounds meet the ball; it never
// shrinks the ball (returns false).
bool add_triangle(RTCPointQueryFunctionArguments* args) {
  auto& q = *static_cast<AreaQuery*>(args->userPtr);
  const uint32_t t = args->primID;
  if (q.map_of_triangle[t] != q.map) return false;
  const uint32_t polygon = q.mesh->triangle_polygon[t];
  if (q.filter && dot(q.normals[polygon], q.filter->normal) < q.filter->normal_cos) return false;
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
    return false;
  }
  q.sum += q.filter ? triangle_ball_slab_area(a, b, c, q.x, q.r, q.n, q.filter->half_width)
                    : triangle_ball_area(a, b, c, q.x, q.r);
  return false;
}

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
  RTCPointQuery query;
  query.x = x.x, query.y = x.y, query.z = x.z;
  query.radius = r * (1 + 1e-6f), query.time = 0;  // a touching triangle adds ~0: never miss one
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene_.handle(), &query, &context, add_triangle, &q);
  return q.sum;
}

}  // namespace pmlab
