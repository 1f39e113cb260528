// The readers refuse what they would have read wrongly, as a user meets it:
// a photon file with a NaN, infinite or negative record; a CSV field with a
// NUL byte (read as its prefix before); a queries file whose columns would
// repeat the output's; a reference-cache entry that is a directory. Each
// exits 1 naming the file (and record, line or column) and leaves an
// existing output as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "test_util.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

using test::expect_failure;
using test::read_file;
using test::run_pmlab;
using test::RunResult;
using test::write_file;

// photon_file.h: a 120-byte header, then 40-byte records (position, power,
// direction as f32[3] at 0, 12 and 24; the polygon at 36).
constexpr size_t kHeader = 120, kRecord = 40;

std::string traced_photons() {
  static const std::string path = [] {
    const std::string p = test::fresh_dir("readers-photons") + "/good.pmph";
    RunResult r = run_pmlab({"trace", "--scene", "cornell", "--photons", "200", "--out", p});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return p;
  }();
  return path;
}

// The good file with one float of record `index` replaced.
std::string with_float(const std::string& name, size_t index, size_t offset, float value) {
  std::string bytes = read_file(traced_photons());
  EXPECT_GT(bytes.size(), kHeader + (index + 1) * kRecord);
  std::memcpy(&bytes[kHeader + index * kRecord + offset], &value, sizeof value);
  return write_file("readers-photons/" + name, bytes);
}

TEST(ReadersCli, PhotonRecordsMustBeFinitePowersAtLeastZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  struct Case {
    std::string name;
    size_t index, offset;
    float value;
    std::string message;
  };
  const Case cases[] = {
      {"nan-position.pmph", 5, 0, nan, "photon 5: position is not finite"},
      {"inf-position.pmph", 0, 8, -inf, "photon 0: position is not finite"},
      {"nan-direction.pmph", 7, 28, nan, "photon 7: direction is not finite"},
      {"inf-power.pmph", 3, 12, inf, "photon 3: power is not a finite value >= 0"},
      {"nan-power.pmph", 9, 20, nan, "photon 9: power is not a finite value >= 0"},
      {"negative-power.pmph", 11, 16, -1.0f, "photon 11: power is not a finite value >= 0"},
  };
  const std::string out = test::fresh_dir("readers-photons-out") + "/kept.pmph";
  std::ofstream(out) << "kept";
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string bad = with_float(c.name, c.index, c.offset, c.value);
    // trace re-reads a photon file and writes it out again; irradiance uses it.
    expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons-in", bad, "--out", out}), 1,
                   bad + ": " + c.message);
    EXPECT_EQ(read_file(out), "kept");
  }
  // The untouched file still reads.
  RunResult good = run_pmlab({"trace", "--scene", "cornell", "--photons-in", traced_photons()});
  EXPECT_EQ(good.exit_code, 0) << good.err;
}

TEST(ReadersCli, PhotonFileHeaderPowerMustBeFinite) {
  std::string bytes = read_file(traced_photons());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bytes[88 + 4], &nan, sizeof nan);  // emitted power, green
  const std::string bad = write_file("readers-photons/nan-emitted.pmph", bytes);
  expect_failure(run_pmlab({"trace", "--scene", "cornell", "--photons-in", bad}), 1,
                 bad + ": corrupt photon file header (emitted power");
}

TEST(ReadersCli, ACsvFieldWithANulByteIsRefusedWithItsLine) {
  using namespace std::string_literals;
  const std::string points = write_file("readers-nul/points.csv", "x,y,z\n0,0,0\n1,2,3\0junk\n"s);
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", points, "--queries", "random:10",
                            "--k", "1"}),
                 1, points + ":3: NUL byte at character 6");
  const std::string header = write_file("readers-nul/header.csv", "x,y\0,z\n0,0,0\n"s);
  expect_failure(run_pmlab({"knn", "--index", "brute", "--points", header, "--queries", "random:10",
                            "--k", "1"}),
                 1, header + ":1: NUL byte");

  // compare's inputs, and with them every result CSV, read through the same reader.
  const std::string reference = write_file("readers-nul/R.csv",
                                           "x,y,z,nx,ny,nz,face,e_r,e_g,e_b,se_r,se_g,se_b\n"
                                           "0,0,0,0,1,0,0,1,1,1,0,0,0\n");
  const std::string estimate = write_file("readers-nul/E.csv",
                                          "x,y,z,nx,ny,nz,face,e_r,e_g,e_b,n_found,r2\n"
                                          "0,0,0,0,1,0,0,1\0 5,1,1,50,0.1\n"s);
  expect_failure(run_pmlab({"compare", "--estimate", estimate, "--reference", reference}), 1,
                 estimate + ":2: NUL byte");
}

// The furnace's z_min face (face 4, z = -0.5, normal +z) at its centre, with
// an extra column.
std::string queries_with(const std::string& name, const std::string& column) {
  return write_file("readers-queries/" + name, "x,y,z,nx,ny,nz,face," + column +
                                                   "\n0,0,-0.5,0,0,1,4,7\n0.1,0,-0.5,0,0,1,4,8\n");
}

TEST(ReadersCli, AQueriesColumnNamedLikeAnOutputColumnIsRefused) {
  const std::string out = test::fresh_dir("readers-queries-out") + "/out.csv";
  for (const std::string column : {"e_r", "n_found", "r2"}) {
    SCOPED_TRACE(column);
    std::ofstream(out) << "kept";
    const std::string q = queries_with("irradiance-" + column + ".csv", column);
    expect_failure(run_pmlab({"irradiance", "--scene", "furnace", "--photons", "1e3", "--queries",
                              q, "--out", out}),
                   1, q + ":1: column '" + column + "' has the name of an output column");
    EXPECT_EQ(read_file(out), "kept");
  }
  for (const std::string column : {"e_g", "se_b"}) {
    SCOPED_TRACE(column);
    std::ofstream(out) << "kept";
    const std::string q = queries_with("reference-" + column + ".csv", column);
    expect_failure(run_pmlab({"reference", "--scene", "furnace", "--paths", "2", "--no-cache",
                              "--queries", q, "--out", out}),
                   1, q + ":1: column '" + column + "' has the name of an output column");
    EXPECT_EQ(read_file(out), "kept");
  }
  // Another extra column is carried through, once.
  const std::string q = queries_with("tag.csv", "tag");
  RunResult r = run_pmlab(
      {"irradiance", "--scene", "furnace", "--photons", "1e3", "--queries", q, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(out).substr(0, read_file(out).find('\n')),
            "x,y,z,nx,ny,nz,face,tag,e_r,e_g,e_b,n_found,r2");
  // A column given twice in one header is refused by every CSV reader.
  const std::string twice = queries_with("twice.csv", "x");
  expect_failure(run_pmlab({"irradiance", "--scene", "furnace", "--photons", "1e3", "--queries",
                            twice, "--out", out}),
                 1, twice + ":1: column 'x' given twice");
}

// A query point beyond Embree's range (infinite in float, or merely beyond
// 1.844e18) is a ray Embree aborts on (exit 134): found by fuzz/reference_csv_fuzz.
TEST(ReadersCli, AQueryPointBeyondTheSceneRangeIsRefusedWithItsLine) {
  const std::string out = test::fresh_dir("readers-far") + "/out.csv";
  std::ofstream(out) << "kept";
  const std::string q = write_file("readers-far/q.csv", "x,y,z,nx,ny,nz,face\n1e80,1,1,0,1,0,-1\n");
  expect_failure(run_pmlab({"irradiance", "--scene", "furnace", "--photons", "1e3", "--queries", q,
                            "--out", out}),
                 1, q + ":2: the position (x, y, z) lies beyond +-2.305e+17 of the scene's centre");
  EXPECT_EQ(read_file(out), "kept");
}

TEST(ReadersCli, AReferenceCacheEntryThatIsADirectoryIsNamed) {
  const std::string dir = test::fresh_dir("readers-cache");
  const std::string cache = dir + "/cache", out = dir + "/ref.csv";
  const std::string q = queries_with("cache.csv", "tag");
  const std::vector<std::string> args = {"reference", "--scene",     "furnace", "--paths",
                                         "2",         "--queries",   q,         "--out",
                                         out,         "--cache-dir", cache};
  RunResult first = run_pmlab(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(cache)) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 1u);
  fs::remove(entries[0]);
  fs::create_directory(entries[0]);
  std::ofstream(out) << "kept";
  expect_failure(run_pmlab(args), 1,
                 entries[0].string() + ": the reference cache entry is a directory");
  EXPECT_EQ(read_file(out), "kept");
  EXPECT_TRUE(fs::is_directory(entries[0]));
}

}  // namespace
}  // namespace pmlab
