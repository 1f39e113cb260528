// Surface query files (docs/formats.md, "Formats"): x,y,z,nx,ny,nz,face in world
// coordinates, face = polygon index or -1 to find it by a short ray along
// -n; extra columns are carried through to the output.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "photon/irradiance.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

struct SurfaceQueryFile {
  std::vector<std::string> columns;            // as in the file
  std::vector<std::vector<std::string>> rows;  // the fields as written (face resolved)
  std::vector<SurfaceQuery> queries;           // in the mesh's frame
  size_t face_column = 0;
};

// How far a query point may lie from its polygon, and how far the ray that
// finds a face of -1 looks: a fraction of the scene's bounding-box diagonal.
constexpr double kQueryTolerance = 1e-4;

// InputError naming file and line for: a missing column, a bad number, a zero
// or non-finite normal, a face out of range or degenerate, a point farther
// than the tolerance from its polygon, a face of -1 with no polygon found, a
// column named like one of output_columns (the columns the caller's output
// adds after the query columns: the output's header would hold it twice).
SurfaceQueryFile read_surface_queries(const std::string& path, const Mesh& mesh,
                                      const EmbreeScene& scene,
                                      const std::vector<std::string>& output_columns = {});

// The seed of the scene sweep's random queries (and of surface:N without one).
constexpr uint64_t kSurfaceQuerySeed = 7;

// n query points uniform by area over the triangles of the queryable polygons
// (scene/surface_area.h), drawn from the one stream Rng(seed, 0), each with
// its polygon's front normal, in the mesh's frame: the scene sweep's queries
// and the surface:N data sets (study/dataset.h). InputError when the scene has
// no surface to sample.
std::vector<SurfaceQuery> sample_surface_queries(const Mesh& mesh, size_t n, uint64_t seed);

// Distance from p to the polygon (its triangles), in the mesh's frame.
double distance_to_polygon(const Mesh& mesh, uint32_t polygon, const Vec3d& p);

}  // namespace pmlab
