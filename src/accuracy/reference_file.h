// A reference file as `pmlab reference` writes it: surface queries (their
// columns, DESIGN.md "Formats") with the reference irradiance e_r,e_g,e_b,
// its standard error se_r,se_g,se_b, the scene_id of the scene it was
// computed on and, when present, each point's region. The scene sweep scores
// its estimates against one (src/error_metrics.h).
#pragma once

#include <string>
#include <vector>

#include "base/rgb.h"
#include "photon/irradiance.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

struct ReferenceSet {
  std::vector<SurfaceQuery> queries;  // in the mesh's frame
  std::vector<Rgb> value, se;
  std::vector<std::string> region;  // "" for every point when the file has no `region`
};

// The loaded scene (photon_file.h's scene_hash: geometry and materials) and
// where it sits in the world, as 16 hex digits.
std::string scene_id(const Mesh& mesh);

// InputError naming the file and line for what read_surface_queries refuses
// (polygon ids of another scene among it), a scene_id other than the mesh's
// (another scene's materials or lights on the same polygons), a missing or
// bad value column, or a negative standard error. A file without scene_id
// (written by hand) is taken as it is.
ReferenceSet read_reference_file(const std::string& path, const Mesh& mesh,
                                 const EmbreeScene& scene);

}  // namespace pmlab
