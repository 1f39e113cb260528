// A header-aware CSV reader that every table of pmlab reads through (points,
// surface queries, references, estimates), and the field and number forms its
// writers use.
#pragma once

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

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
  // count differs from the header's, a quote is malformed or the line holds a
  // NUL byte (the header's too, in the constructor).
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

}  // namespace pmlab
