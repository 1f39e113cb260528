// Photon files round-trip bit for bit, and every kind of bad file is an
// InputError naming it. Also the memory budget check.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "base/error.h"
#include "base/memory_budget.h"
#include "photon/photon_file.h"
#include "scene/scene.h"
#include "test_util.h"
#include "trace_checks.h"

namespace fs = std::filesystem;

namespace pmlab {
namespace {

struct Traced {
  Scene scene;
  TraceParams params;
  TraceResult result;
};

const Traced& cornell() {
  static const Traced t = [] {
    Traced t{load_scene("cornell"), {}, {}};
    t.params.photons = 3000;
    t.params.seed = 42;
    t.params.map = MapKind::global;
    t.params.max_depth = 7;
    t.params.batch = 256;
    EmbreeScene embree(t.scene.mesh);
    t.result = trace_photons(t.scene.mesh, embree, t.params);
    return t;
  }();
  return t;
}

std::string written(const std::string& name) {
  const std::string path = test::temp_dir() + "/" + name;
  write_photon_file(path, cornell().scene.mesh, cornell().params, cornell().result);
  return path;
}

void overwrite(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

template <typename T>
void patch(const std::string& path, size_t offset, T value) {
  std::string bytes = test::read_file(path);
  ASSERT_LE(offset + sizeof value, bytes.size());
  std::memcpy(bytes.data() + offset, &value, sizeof value);
  overwrite(path, bytes);
}

// Reading path fails with an InputError that names the file and says `what`.
void expect_bad(const std::string& path, const std::string& what,
                const Mesh& mesh = cornell().scene.mesh) {
  try {
    read_photon_file(path, mesh, nullptr);
    ADD_FAILURE() << "no error for " << what;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

TEST(PhotonFile, RoundTripIsBitwise) {
  const std::string path = written("round.pmph");
  const Traced& t = cornell();
  EXPECT_EQ(fs::file_size(path), kPhotonFileHeaderBytes + 40 * t.result.photons.size());
  TraceParams params;
  TraceResult r = read_photon_file(path, t.scene.mesh, &params);
  ASSERT_EQ(r.photons.size(), t.result.photons.size());
  EXPECT_TRUE(test::same_photons(r.photons, t.result.photons));
  EXPECT_EQ(params.photons, t.params.photons);
  EXPECT_EQ(params.seed, t.params.seed);
  EXPECT_EQ(params.map, t.params.map);
  EXPECT_EQ(params.max_depth, t.params.max_depth);
  EXPECT_EQ(params.batch, t.params.batch);
  test::expect_same_trace_stats(r.stats, t.result.stats);
  EXPECT_EQ(r.stats.seconds, t.result.stats.seconds);
  EXPECT_EQ(test::read_file(path).substr(0, 4), "PMPH");
}

TEST(PhotonFile, SceneHashFollowsGeometryAndMaterials) {
  const Mesh& mesh = cornell().scene.mesh;
  EXPECT_EQ(scene_hash(mesh), scene_hash(load_scene("cornell").mesh));
  SceneOptions darker;
  darker.albedo_scale = 0.9f;
  EXPECT_NE(scene_hash(mesh), scene_hash(load_scene("cornell", darker).mesh));
  EXPECT_NE(scene_hash(mesh), scene_hash(load_scene("cornell:le=2").mesh));
  EXPECT_NE(scene_hash(load_scene("furnace").mesh), scene_hash(load_scene("furnace:rho=0.6").mesh));
}

TEST(PhotonFile, BadFilesAreInputErrorsNamingTheFile) {
  std::string path = written("magic.pmph");
  overwrite(path, "hello, this is not a photon file at all");
  expect_bad(path, "not a photon file");
  overwrite(path, "");
  expect_bad(path, "not a photon file");
  expect_bad(test::temp_dir() + "/absent.pmph", "cannot open");

  path = written("short-header.pmph");
  overwrite(path, test::read_file(path).substr(0, 60));
  expect_bad(path, "truncated");

  path = written("version.pmph");
  patch<uint32_t>(path, 4, 2);
  expect_bad(path, "version 2");

  path = written("scene.pmph");
  expect_bad(path, "another scene", load_scene("furnace").mesh);
  SceneOptions brighter;
  brighter.emitters.push_back({"light", Rgb(1)});
  expect_bad(path, "another scene", load_scene("cornell", brighter).mesh);

  path = written("truncated.pmph");
  std::string bytes = test::read_file(path);
  overwrite(path, bytes.substr(0, bytes.size() - 10));
  expect_bad(path, "truncated");
  overwrite(path, bytes.substr(0, bytes.size() - 40));
  expect_bad(path, "truncated");
  overwrite(path, bytes + std::string(40, '\0'));
  expect_bad(path, "oversized");
  overwrite(path, bytes + "x");
  expect_bad(path, "oversized");

  path = written("layout.pmph");
  patch<uint32_t>(path, 116, 9);
  expect_bad(path, "unknown photon record layout 9");
  path = written("record-size.pmph");
  patch<uint32_t>(path, 112, 48);
  expect_bad(path, "unknown photon record layout");

  path = written("polygon.pmph");
  patch<uint32_t>(path, kPhotonFileHeaderBytes + 40 * 17 + 36, 16);  // cornell has 16
  expect_bad(path, "photon 17: polygon id 16 out of range");

  path = written("map.pmph");
  patch<uint32_t>(path, 24, 5);
  expect_bad(path, "corrupt");
}

TEST(PhotonFile, NonFiniteOrNegativeRecordsAreRefusedByIndexAndField) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const size_t record = kPhotonFileHeaderBytes + 40 * 23;
  struct Case {
    size_t offset;
    float value;
    const char* what;
  };
  for (const Case& c : {Case{0, nan, "photon 23: position is not finite"},
                        Case{4, inf, "photon 23: position is not finite"},
                        Case{32, -inf, "photon 23: direction is not finite"},
                        Case{12, nan, "photon 23: power is not a finite value >= 0"},
                        Case{16, inf, "photon 23: power is not a finite value >= 0"},
                        Case{20, -0.5f, "photon 23: power is not a finite value >= 0"}}) {
    const std::string path = written("record.pmph");
    patch<float>(path, record + c.offset, c.value);
    expect_bad(path, c.what);
  }
  // A power of exactly 0 is a photon like any other.
  const std::string zero = written("zero-power.pmph");
  patch<float>(zero, record + 12, 0.0f);
  EXPECT_NO_THROW(read_photon_file(zero, cornell().scene.mesh, nullptr));

  const std::string header = written("header-power.pmph");
  patch<float>(header, 88, -1.0f);
  expect_bad(header, "corrupt photon file header (emitted power -1,");
  const std::string seconds = written("header-seconds.pmph");
  patch<double>(seconds, 104, nan);
  expect_bad(seconds, "tracing time nan s");
}

TEST(PhotonFile, UnwritablePathIsAnInputErrorAndLeavesNothing) {
  const std::string dir = test::fresh_dir("unwritable");
  const Traced& t = cornell();
  EXPECT_THROW(write_photon_file(dir + "/no/such/dir/p.pmph", t.scene.mesh, t.params, t.result),
               InputError);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(MemoryBudget, RefusesUpFrontWithTheEstimate) {
  EXPECT_GT(available_memory_bytes(), size_t(1) << 20);
  EXPECT_NO_THROW(check_memory(1024, "--photons 25"));
  try {
    check_memory(saturating_bytes(size_t(2e15), 40), "--photons 2000000000000000",
                 "40 B per photon");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("--photons 2000000000000000 needs about 80.0 PB (40 B per photon), ", 0), 0u)
        << m;
    EXPECT_NE(m.find(" available"), std::string::npos) << m;
  }
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(3.1e9), "3.10 GB");
  EXPECT_EQ(format_bytes(80e9), "80.0 GB");
  EXPECT_EQ(saturating_bytes(SIZE_MAX / 2, 40), SIZE_MAX);
  EXPECT_EQ(saturating_bytes(1000, 40), 40000u);
}

}  // namespace
}  // namespace pmlab
