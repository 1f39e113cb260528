// The surfaces each photon map's photons lie on, for `--area surface`: the
// area of a map's triangles inside the search ball (and, for a shared map,
// inside the disc filter's slab and facing like the query), found by an
// Embree point query over the scene's BVH (the ray tracer's, which already
// holds the triangles), or for a map of few triangles a loop over them.
#pragma once

#include <cstdint>
#include <vector>

#include "base/vec3.h"
#include "photon/photon_map_set.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

// A shared map's filters, as the estimate applies them to its photons: the
// slab |n . (y - x)| <= half_width about the tangent plane, and polygons
// whose normal n_p has n_p . n >= normal_cos.
struct SurfaceFilter {
  Vec3f normal;
  float half_width;
  float normal_cos;
};

class MapSurfaces {
 public:
  // The mesh, scene and maps must outlive this.
  MapSurfaces(const Mesh& mesh, const EmbreeScene& scene, const PhotonMapSet& maps);

  // The area of map `map`'s triangles inside the ball of radius r about x;
  // with a filter, only the triangles it admits, clipped to its slab.
  // Thread-safe.
  double area(const Vec3f& x, float r, int map, const SurfaceFilter* filter) const;

  // The unit normal of a polygon's front side.
  const Vec3f& normal(uint32_t polygon) const { return normals_[polygon]; }

 private:
  const Mesh& mesh_;
  const EmbreeScene& scene_;
  std::vector<int32_t> map_of_triangle_;
  std::vector<double> triangle_area_;
  std::vector<Vec3f> normals_;  // per polygon
  // Each map's triangles (map m's are triangles_[first_[m] .. first_[m + 1]))
  // and each triangle's bounding sphere: a map of few triangles is searched
  // by a loop over them, without the BVH's traversal of the other maps'.
  std::vector<uint32_t> first_, triangles_;
  std::vector<Vec3d> centre_;
  std::vector<double> radius_;
};

}  // namespace pmlab
