// Scene files through `pmlab scene`, as a user runs it: inputs the fuzz
// harness (fuzz/scene_toml_fuzz) checks, found loading silently wrong.
#include <gtest/gtest.h>

#include "test_util.h"

namespace pmlab {
namespace {

using test::expect_failure;
using test::run_pmlab;
using test::write_file;

// A transform that takes positions beyond float range: the mesh stores
// floats, so they became infinite and the whole scene degenerate, with exit 0.
TEST(SceneFileCli, TransformBeyondFloatRangeIsRefused) {
  const std::string toml =
      write_file("scene_file_cli/big.toml", "[[mesh]]\nbuiltin = \"cornell\"\nscale = 1e300\n");
  expect_failure(run_pmlab({"scene", "--scene", toml}), 1,
                 toml +
                     ":1: mesh: the transform (mesh.scale, mesh.translate) makes a position "
                     "non-finite or outside float range");
  const std::string light = write_file("scene_file_cli/light.toml",
                                       "[[mesh]]\nbuiltin = \"cornell\"\n[[light]]\n"
                                       "corner = [0, 3e38, 0]\nu = [1, 0, 0]\nv = [0, 3e38, 0]\n"
                                       "radiance = 1\n");
  expect_failure(run_pmlab({"scene", "--scene", light}), 1,
                 light + ":3: light: a vertex is not finite or outside float range");
}

}  // namespace
}  // namespace pmlab
