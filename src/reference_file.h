// A reference file as `pmlab reference` writes it: surface queries (their
// columns, DESIGN.md "Formats") with the reference irradiance e_r,e_g,e_b,
// its standard error se_r,se_g,se_b and, when present, each point's region.
// The scene sweep scores its estimates against one (src/error_metrics.h).
#pragma once

#include <string>
#include <vector>

#include "embree_scene.h"
#include "irradiance.h"
#include "mesh.h"
#include "rgb.h"

namespace pmlab {

struct ReferenceSet {
  std::vector<SurfaceQuery> queries;  // in the mesh's frame
  std::vector<Rgb> value, se;
  std::vector<std::string> region;  // "" for every point when the file has no `region`
};

// InputError naming the file and line for what read_surface_queries refuses
// (polygon ids of another scene among it), a missing or bad value column, or
// a negative standard error.
ReferenceSet read_reference_file(const std::string& path, const Mesh& mesh,
                                 const EmbreeScene& scene);

}  // namespace pmlab
