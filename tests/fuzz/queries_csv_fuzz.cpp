// Surface query files (irradiance and reference --queries) and sample set
// files, read against the built-in Cornell box. A read that succeeds must give
// one query per row on a non-degenerate polygon of the scene, with a finite
// position and a unit normal (a sample set: the normal as written, nonzero).
#include <cmath>

#include "accuracy/sample_set.h"
#include "fuzz_support.h"
#include "photon/surface_queries.h"

using namespace pmlab;

namespace {

// A sample set keeps its normals as written (read_sample_set_csv): nonzero
// then, not unit.
void check_query(const SurfaceQuery& q, const Mesh& mesh, bool unit_normal) {
  if (q.polygon >= mesh.polygon_count() || mesh.degenerate[q.polygon])
    fuzz::fail("a query on a missing or degenerate polygon");
  if (!isfinite(q.position) || !isfinite(q.normal)) fuzz::fail("a query is not finite");
  const double len = length(Vec3d(q.normal));
  if (unit_normal ? std::fabs(len - 1) > 1e-3 : !(len > 0))
    fuzz::fail("a query's normal is not unit (or, in a sample set, zero)");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Mesh& mesh = fuzz::cornell().mesh;
  const std::string path = fuzz::write_input("queries.csv", data, size);
  fuzz::refused_or_ran([&] {
    const SurfaceQueryFile f = read_surface_queries(path, mesh, fuzz::cornell_embree());
    if (f.rows.size() != f.queries.size() || f.face_column >= f.columns.size())
      fuzz::fail("rows and queries differ in number");
    for (const auto& row : f.rows)
      if (row.size() != f.columns.size()) fuzz::fail("a row's field count differs");
    for (const SurfaceQuery& q : f.queries) check_query(q, mesh, true);
  });
  fuzz::refused_or_ran([&] {
    for (const SamplePoint& p : read_sample_set_csv(path, mesh)) {
      check_query(p.query, mesh, false);
      if (size_t(p.region) >= kRegions) fuzz::fail("a region out of range");
    }
  });
  return 0;
}
