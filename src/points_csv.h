// CSV files of points and neighbours (DESIGN.md, "Formats"), a header-aware
// CSV reader that other tables (surface queries, extra columns) reuse, and the
// random:N[:seed] point generator.
#pragma once

#include <cstdint>
#include <fstream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "index.h"
#include "vec3.h"

namespace pmlab {

// Reads a CSV file with a header row, one row at a time, with typed getters
// and "file:line: " on every error. Fields may be quoted ("a,b"; "" is a
// quote), spaces around fields are trimmed, blank lines are skipped (they
// still count as lines), CRLF line ends, a UTF-8 BOM and a missing final
// newline are accepted. Column names are case-sensitive.
class CsvReader {
 public:
  // Opens the file and reads the header. InputError: unreadable, empty, an
  // empty or repeated column name.
  explicit CsvReader(const std::string& path);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::optional<size_t> find_column(const std::string& name) const;
  // InputError at the header line, listing the header, when it is absent.
  size_t column(const std::string& name) const;

  // Moves to the next row; false at the end. InputError when the row's field
  // count differs from the header's or a quote is malformed.
  bool next();
  long line() const { return line_; }  // of the current row, 1-based

  const std::string& text(size_t col) const { return fields_.at(col); }
  // The field as a finite number; InputError naming line and column when it
  // is empty, not a number, NaN or infinite.
  double number(size_t col) const;
  // The same with NaN and infinities accepted ("nan", "inf", "-inf" as printf
  // writes them): for results that may be unusable and are to be counted.
  double any_number(size_t col) const;
  long integer(size_t col) const;

 private:
  bool read_record();  // the next non-blank line into fields_
  [[noreturn]] void fail(size_t col, const std::string& what) const;

  std::string path_;
  std::ifstream in_;
  std::vector<std::string> columns_, fields_;
  std::string buffer_;
  long line_ = 0, header_line_ = 0;
};

// Quotes a text field for a CSV writer when the reader above would not read
// it back unchanged (comma, quote, leading or trailing space, empty).
std::string csv_field(const std::string& text);

// A number for a result CSV: %.9g, enough digits for any float to read back
// exactly (pmlab irradiance, pmlab reference).
std::string csv_number(double v);

// The x, y, z columns of a CSV file (other columns are ignored). InputError
// also for values outside float range and for a file without rows.
std::vector<Vec3f> read_points_csv(const std::string& path);

// n points uniform in [0, 1)^3, the same on every platform and thread count:
// coordinate c of point i is the top 24 bits of output 3i + c of splitmix64
// seeded with `seed`, times 2^-24.
std::vector<Vec3f> random_points(size_t n, uint64_t seed);

// A --points or --queries argument: "random:N[:seed]" (1 <= N <= 1e9, N and
// seed decimal integers, seed default_seed when absent), else a CSV path
// (./random:5 names a file). UsageError for a bad N or seed.
std::vector<Vec3f> load_points(const std::string& source, uint64_t default_seed);

// Neighbours CSV: header query,rank,id,dist2; answers[q] is query q's result
// in any order, written sorted by (dist2, id) so rank 0 is the nearest;
// dist2 in the shortest form that reads back to the same float.
void write_neighbours_csv(std::ostream& os, const std::vector<std::vector<Neighbor>>& answers);

}  // namespace pmlab
