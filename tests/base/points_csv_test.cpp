// The CSV reader, points CSV files, the random:N generator and atomic output
// files: the happy paths and every bad input with its file:line.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/atomic_file.h"
#include "base/csv.h"
#include "base/error.h"
#include "base/points_csv.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::write_file;

// The message of the InputError that f throws, or "no error".
template <typename F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

std::string points_error(const std::string& name, const std::string& text) {
  std::string path = write_file("points/" + name, text);
  return input_error([&] { read_points_csv(path); });
}

void expect_points_error(const std::string& name, const std::string& text, long line,
                         const std::string& what) {
  std::string path = (fs::path(test::temp_dir()) / "points" / name).string();
  std::string expected = (line > 0 ? path + ":" + std::to_string(line) : path) + ": ";
  std::string message = points_error(name, text);
  EXPECT_TRUE(starts_with(message, expected)) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

// Every entry of a directory, to check that nothing was left behind.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

TEST(PointsCsv, ReadsExtraColumnsCrlfAndNoFinalNewline) {
  std::string path = write_file(
      "points/ok.csv", "\xEF\xBB\xBFregion, z ,x,y\r\nfloor,3,1,2\r\n\r\n\"a,b\",-6,4e0,5.5");
  std::vector<Vec3f> p = read_points_csv(path);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], Vec3f(1, 2, 3));
  EXPECT_EQ(p[1], Vec3f(4, 5.5f, -6));
}

TEST(PointsCsv, ReaderKeepsTextColumnsAndLines) {
  std::string path =
      write_file("points/table.csv", "x,name,face\n1,plain,7\n\n2,\"say \"\"hi\"\", ok\",-1\n");
  CsvReader csv(path);
  EXPECT_EQ(csv.columns(), (std::vector<std::string>{"x", "name", "face"}));
  EXPECT_FALSE(csv.find_column("y"));
  const size_t name = csv.column("name"), face = csv.column("face");
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 2);
  EXPECT_EQ(csv.text(name), "plain");
  EXPECT_EQ(csv.integer(face), 7);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.line(), 4);  // the blank line counts
  EXPECT_EQ(csv.text(name), "say \"hi\", ok");
  EXPECT_EQ(csv.integer(face), -1);
  EXPECT_FALSE(csv.next());
  EXPECT_THROW(csv.column("y"), InputError);
}

TEST(PointsCsv, CsvFieldQuotesOnlyWhenNeeded) {
  EXPECT_EQ(csv_field("floor"), "floor");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field(" pad"), "\" pad\"");
  EXPECT_EQ(csv_field(""), "\"\"");
  // What the writer quotes, the reader reads back unchanged.
  std::string path = write_file("points/roundtrip.csv",
                                "a,b\n" + csv_field("x, \"y\" ") + "," + csv_field("") + "\n");
  CsvReader csv(path);
  ASSERT_TRUE(csv.next());
  EXPECT_EQ(csv.text(0), "x, \"y\" ");
  EXPECT_EQ(csv.text(1), "");
}

TEST(PointsCsv, BadInputNamesFileAndLine) {
  expect_points_error("empty.csv", "", 0, "empty file");
  expect_points_error("blank.csv", "\n \n", 0, "empty file");
  expect_points_error("header-only.csv", "x,y,z\n", 0, "no points");
  expect_points_error("misnamed.csv", "x,y,w\n1,2,3\n", 1, "missing column 'z' (header: x,y,w)");
  expect_points_error("upper.csv", "X,Y,Z\n1,2,3\n", 1, "missing column 'x'");
  expect_points_error("twice.csv", "x,y,z,x\n1,2,3,4\n", 1, "column 'x' given twice");
  expect_points_error("unnamed.csv", "x,y,z,\n1,2,3,4\n", 1, "empty column name");
  expect_points_error("short.csv", "x,y,z\n1,2,3\n1,2\n", 3, "2 fields, expected 3");
  expect_points_error("long.csv", "x,y,z\n1,2,3,4\n", 2, "4 fields, expected 3");
  expect_points_error("word.csv", "x,y,z\n1,2,abc\n", 2, "column 'z': not a number: 'abc'");
  expect_points_error("suffix.csv", "x,y,z\n1,2m,3\n", 2, "column 'y': not a number");
  expect_points_error("empty-field.csv", "x,y,z\n1,,3\n", 2, "column 'y': empty field");
  expect_points_error("nan.csv", "x,y,z\n0,0,0\n\n1,nan,3\n", 4, "column 'y': NaN");
  expect_points_error("inf.csv", "x,y,z\n1,2,-inf\n", 2, "column 'z': infinite");
  expect_points_error("huge.csv", "x,y,z\n1e999,2,3\n", 2, "column 'x': out of range");
  expect_points_error("float.csv", "x,y,z\n1,1e39,3\n", 2, "column 'y': 1e39 is outside float");
  expect_points_error("quote.csv", "x,y,z\n1,\"2,3\n", 2, "unterminated quote");
  expect_points_error("after-quote.csv", "x,y,z\n1,\"2\"x,3\n", 2, "text after a closing quote");
  // strtod stops at a NUL: "3\0junk" read as 3 before.
  using namespace std::string_literals;
  expect_points_error("nul.csv", "x,y,z\n1,2,3\0junk\n"s, 2, "NUL byte at character 6");
  expect_points_error("nul-quoted.csv", "x,y,z\n1,2,\"3\0\"\n"s, 2, "NUL byte");
  expect_points_error("nul-header.csv", "x,y,z\0\n1,2,3\n"s, 1, "NUL byte at character 6");
  expect_points_error("nul-blank.csv", "x,y,z\n1,2,3\n\0\n"s, 3, "NUL byte");
  std::string missing = test::temp_dir() + "/points/never-written.csv";
  std::string message = input_error([&] { read_points_csv(missing); });
  EXPECT_TRUE(starts_with(message, missing + ": cannot open")) << message;
  EXPECT_THROW(read_points_csv(test::temp_dir()), InputError);  // a directory
}

TEST(PointsCsv, RandomPointsAreDeterministicAndInTheUnitCube) {
  std::vector<Vec3f> a = random_points(10000, 7);
  EXPECT_EQ(a, random_points(10000, 7));
  EXPECT_NE(a, random_points(10000, 8));
  for (const Vec3f& p : a)
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(p[c], 0.0f);
      EXPECT_LT(p[c], 1.0f);
    }
  // A prefix of a longer run, whatever the thread count: point i depends on i only.
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  std::vector<Vec3f> b = random_points(20000, 7);
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  // Pinned: splitmix64 seeded with 1, its first three outputs' top 24 bits / 2^24.
  EXPECT_EQ(random_points(1, 1)[0],
            Vec3f(9505325 * 0x1p-24f, 12512141 * 0x1p-24f, 16290722 * 0x1p-24f));
  double mean = 0;
  for (const Vec3f& p : a) mean += (p.x + p.y + p.z) / 3.0;
  EXPECT_NEAR(mean / double(a.size()), 0.5, 0.01);
}

TEST(PointsCsv, RandomSourcesReadTheirCountAndSeed) {
  auto read = [](const std::string& text) {
    const std::optional<RandomSource> r = parse_random_source(text);
    EXPECT_TRUE(r.has_value()) << text;
    return r ? std::pair{r->n, r->seed} : std::pair{size_t(0), std::optional<uint64_t>()};
  };
  EXPECT_EQ(read("random:5"), (std::pair{size_t(5), std::optional<uint64_t>()}));
  EXPECT_EQ(read("random:5:9"), (std::pair{size_t(5), std::optional<uint64_t>(9)}));
  EXPECT_FALSE(parse_random_source(write_file("points/two.csv", "x,y,z\n1,2,3\n")));
  EXPECT_FALSE(parse_random_source("./random:5"));  // a file
  // N and seed read as every integer of pmlab (base/parse_integer.h).
  EXPECT_EQ(read("random:1e3").first, 1000u);
  EXPECT_EQ(read("random:+5:1.8e1"), (std::pair{size_t(5), std::optional<uint64_t>(18)}));
  EXPECT_EQ(read("random:5:18446744073709551615").second, UINT64_MAX);
  for (const char* bad : {"random:", "random:-1", "random:0", "random:1.5", "random:abc",
                          "random:0x10", "random:1e10", "random:1000000001",
                          "random:5:", "random:5:x", "random:5:-1", "random:5:1:2", "random:5:0x1",
                          "random:5:18446744073709551616", "random:5:1e20", "random:5:2.5"})
    EXPECT_THROW(parse_random_source(bad), UsageError) << bad;
}

TEST(AtomicFile, CommitWritesTheWholeFile) {
  fs::path dir = fs::path(test::fresh_dir("atomic-commit"));
  std::string path = (dir / "out.csv").string();
  {
    AtomicFile f(path);
    EXPECT_EQ(f.path(), path);
    f.stream() << "a,b\n1,2\n";
    EXPECT_FALSE(fs::exists(path));  // not before commit
    f.commit();
  }
  EXPECT_EQ(test::read_file(path), "a,b\n1,2\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.csv"});
  {
    AtomicFile f(path);  // replaces an existing file
    f.stream() << "new\n";
    f.commit();
  }
  EXPECT_EQ(test::read_file(path), "new\n");
}

TEST(AtomicFile, NoPartialFileWhenAnExceptionComesFirst) {
  fs::path dir = fs::path(test::fresh_dir("atomic-fail"));
  std::string path = (dir / "out.csv").string();
  try {
    AtomicFile f(path);
    f.stream() << "half a file";
    throw std::runtime_error("failed halfway");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(entries(dir).empty());
  // An existing target is left as it was.
  test::write_file("atomic-fail/out.csv", "old\n");
  {
    AtomicFile f(path);
    f.stream() << "never committed";
  }
  EXPECT_EQ(test::read_file(path), "old\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFile, UnwritablePathIsAnInputErrorNamingIt) {
  const std::string missing_dir = test::temp_dir() + "/no/such/dir/out.csv";
  std::string message = input_error([&] { AtomicFile f(missing_dir); });
  EXPECT_TRUE(starts_with(message, missing_dir + ": cannot write")) << message;
  // A directory is a kind of file pmlab does not write to (output_path.h).
  fs::path dir = fs::path(test::fresh_dir("atomic-dir"));
  EXPECT_THROW(AtomicFile f(dir.string()), UsageError);
  EXPECT_TRUE(entries(dir).empty());
}

}  // namespace
}  // namespace pmlab
