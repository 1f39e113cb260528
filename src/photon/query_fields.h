// The query columns of a result file (an estimate CSV, estimate_file.h, or a
// reference CSV, accuracy/reference_file.h) read as written, without a
// scene: what `pmlab compare` matches the rows of two files by. Reading them
// for estimating is read_surface_queries' job (surface_queries.h).
#pragma once

#include <optional>
#include <string>

#include "base/csv.h"
#include "base/vec3.h"

namespace pmlab {

struct QueryFields {
  Vec3d position;                     // world coordinates, as written
  long face = 0;                      // as written (a result file has it resolved)
  std::optional<Vec3d> normal;        // when the file has nx, ny and nz; as written
  std::optional<std::string> region;  // when the file has a `region` column
  // "x,y,z face F" and " normal nx,ny,nz" when there is one: the fields as
  // written, for messages.
  std::string text;
  long line = 0;  // the row's line in its file
};

// The columns of one file: x, y, z and face required, nx, ny, nz (all three,
// else none) and region read when present.
class QueryColumns {
 public:
  // InputError at the header line for a missing x, y, z or face (in that
  // order).
  explicit QueryColumns(const CsvReader& csv);

  // The current row of csv. InputError naming file, line and column for a
  // number that is not finite or not a number, and a face that is not an
  // integer.
  QueryFields read(const CsvReader& csv) const;

 private:
  size_t x_, y_, z_, face_;
  std::optional<size_t> n_[3], region_;
};

}  // namespace pmlab
