// The lexical rules OBJ and MTL files share, defined once: what a line, a
// statement, a word, a number and an index are, and what is not text. The
// OBJ and MTL readers (obj_loader.cpp, mtl_loader.cpp) are built on it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pmlab {

// One statement: a keyword and the words after it, on one line.
struct ObjStatement {
  long line = 0;
  std::string_view keyword;
  std::vector<std::string_view> words;  // after the keyword, split at spaces and tabs
  std::string_view rest;                // the text after the keyword, trimmed: names with spaces
};

// The statements of one OBJ or MTL file, in order. The whole file is read at
// construction (InputError when it cannot be, or is not a regular file). Lines end with LF or CRLF;
// blank lines and lines whose first word starts with '#' are skipped; spaces and tabs before the
// keyword are allowed. next() throws InputError naming the file and line for what is not a text
// statement: a NUL or other control byte (tab aside), a carriage return inside a line, a keyword
// that is not [A-Za-z_][A-Za-z0-9_]*, a line continuation (a final '\'). A UTF-8 byte order mark is
// skipped; a UTF-16 one is refused.
class ObjStatements {
 public:
  // format: "OBJ" or "MTL", for the messages.
  ObjStatements(const std::string& path, const char* format);
  // The next statement; false at the end of the file.
  bool next(ObjStatement& s);
  const std::string& path() const { return path_; }

 private:
  std::string path_, format_, text_;
  size_t pos_ = 0;
  long line_ = 0;
};

// Warnings about lines a reader skips (an unknown keyword, a known one pmlab
// does not read, an unknown material), one per word with its first line and
// count, so that a long file does not flood the output. At most 20 words are
// named; the lines of the others are counted together.
class SkippedLines {
 public:
  // why: the warning's text after the word, e.g. "unknown statement, ignored".
  void add(std::string_view word, long line, const char* why);
  // Appends "file:line: warning: 'word': why (N lines)" to warnings; `others`
  // says what the lines of words past the 20th are.
  void report(const std::string& path, const char* others,
              std::vector<std::string>& warnings) const;

 private:
  struct Entry {
    std::string word;
    const char* why;
    long first_line;
    size_t count;
  };
  std::vector<Entry> entries_;
  size_t others_ = 0;
  long others_line_ = 0;
};

// How many words come before the first that starts with '#' (a trailing
// comment), for statements of numbers.
size_t words_before_comment(const std::vector<std::string_view>& words);

// A real number as OBJ and MTL exporters write it, the one syntax both read:
//   [+-] ( digits [ '.' [digits] ] | '.' digits ) [ (e|E) [+-] digits ]
// Hex floats, "inf", "nan", a lone sign or dot, a bare exponent ("1e") and
// suffixes ("1.5f") are refused, as is a value that overflows a float; one
// below the float range reads as 0 or a subnormal, as any loader gives it
// (a coordinate of 1e-40 is 0 in any scene). `what` names the value in the
// message ("coordinate", "Kd value"). Throws InputError at file:line.
// The value is a float: pmlab has always stored OBJ and MTL values as floats
// (tinyobjloader's real_t), so scenes keep their numbers.
float parse_obj_real(std::string_view word, const std::string& path, long line,
                     const std::string& what);

// An integer [+-]digits, into `out`; false when it is not one. Values beyond
// +-1e18 saturate there (they are out of range for any index anyway).
bool parse_obj_integer(std::string_view word, int64_t& out);

// A word for a message: quoted, bytes outside printable ASCII as \xNN, long
// words cut to 40 characters with "...".
std::string quoted_word(std::string_view word);

}  // namespace pmlab
