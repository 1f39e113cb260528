// Sweep TOML configs: parsed with and without --quick, the grid counted and,
// when small, expanded and every point validated by its kind, as `pmlab
// sweep --dry-run` does before any work.
#include "fuzz_support.h"
#include "study/sweep.h"
#include "study/sweep_config.h"

using namespace pmlab;

namespace {

// Grids above this are counted but not expanded: the fuzzer looks for wrong
// parsing, not for the time a big grid takes.
constexpr size_t kMaxExpanded = 256;

void run(const std::string& text, bool quick) {
  fuzz::refused_or_ran([&] {
    const SweepConfig config = parse_sweep_config(text, "sweep.toml", quick);
    const size_t n = grid_size(config);
    if (n > kMaxExpanded) return;
    const std::vector<BuildGroup> groups = expand_grid(config, 1);
    size_t next = 0;
    const std::unique_ptr<SweepKind> kind = sweep_kind_info(config.kind).make();
    for (const BuildGroup& g : groups)
      for (const GridPoint& p : g.points) {
        if (p.index != next++) fuzz::fail("grid points out of order");
        validate_point(config, *kind, p.params);
      }
    if (next != n)
      fuzz::fail("grid_size says " + std::to_string(n) + " points, the grid has " +
                 std::to_string(next));
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  run(text, false);
  run(text, true);
  return 0;
}
