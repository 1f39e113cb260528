// The reference CSV that `pmlab reference --queries --out` writes (docs/formats.md,
// "Formats"): the columns of its surface query file but scene_id, followed
// by the reference irradiance e_r,e_g,e_b, its standard error se_r,se_g,se_b
// and the scene_id of the scene it was computed on; any other query column
// (a point's `region`, say) is carried through. Its writer, its reader
// without a scene (`pmlab compare`, accuracy/comparison.h) and its reader
// against the scene (the scene sweep scores its estimates against one,
// src/study/kinds/scene.cpp).
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "base/csv.h"
#include "base/rgb.h"
#include "photon/irradiance.h"
#include "photon/query_fields.h"
#include "photon/surface_queries.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

// The loaded scene (photon_file.h's scene_hash: geometry and materials) and
// where it sits in the world, as 16 hex digits.
std::string scene_id(const Mesh& mesh);

// The value columns a reference CSV adds after the query columns: e_r, e_g,
// e_b, se_r, se_g, se_b (a query file must not have them:
// read_surface_queries). scene_id follows them; a query file's scene_id is
// replaced, not repeated.
const std::vector<std::string>& reference_value_columns();

// Row i: the query file's fields but its scene_id column, if any (csv_field),
// value[i] and se[i] (csv_number: %.9g, every float reads back exactly) and
// scene_id. value and se have one entry per query.
void write_reference_csv(std::ostream& os, const SurfaceQueryFile& queries,
                         const std::vector<Rgb>& value, const std::vector<Rgb>& se,
                         const std::string& scene_id);

struct ReferenceRow {
  QueryFields point;
  Rgb value, se;                        // finite floats, se >= 0
  std::optional<std::string> scene_id;  // when the file has the column
};

// A reference CSV, row by row, without a scene. Required columns: x, y, z,
// face, then e_r, se_r, e_g, se_g, e_b, se_b (a missing one is named in that
// order); the normal, region and scene_id are read when present. Every error
// is an InputError naming the file and line: a missing column (at the
// header), a field count that differs from the header's, a position, normal
// or face that is not a finite number (an integer), a value or standard
// error that is not a finite number or outside float range, a negative
// standard error.
class ReferenceReader {
 public:
  explicit ReferenceReader(const std::string& path);
  const std::string& path() const { return csv_.path(); }
  // The next row into row; false at the end.
  bool next(ReferenceRow& row);

 private:
  float channel(size_t col, bool se) const;

  CsvReader csv_;
  QueryColumns point_;
  size_t e_[3], se_[3];
  std::optional<size_t> scene_id_;
};

// All the rows (ReferenceReader's errors; none for a file without rows).
std::vector<ReferenceRow> read_reference_csv(const std::string& path);

// A reference CSV read against the scene it is for.
struct ReferenceSet {
  std::vector<SurfaceQuery> queries;  // in the mesh's frame
  std::vector<Rgb> value, se;
  std::vector<std::string> region;  // "" for every point when the file has no `region`
};

// InputError naming the file and line for what read_surface_queries refuses
// (polygon ids of another scene among it), what ReferenceReader refuses, and
// a scene_id other than the mesh's (another scene's materials or lights on
// the same polygons). A file without scene_id (written by hand) is taken as
// it is.
ReferenceSet read_reference_file(const std::string& path, const Mesh& mesh,
                                 const EmbreeScene& scene);

}  // namespace pmlab
