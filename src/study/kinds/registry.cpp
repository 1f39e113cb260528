// The sweep kinds, in the order --describe lists them: one line each. A kind
// is one file of this folder defining its make function (sweep.h).
#include "study/sweep.h"

namespace pmlab {

std::unique_ptr<SweepKind> make_index_sweep();
std::unique_ptr<SweepKind> make_scene_sweep();
std::unique_ptr<SweepKind> make_cachesim_sweep();

const std::vector<SweepKindInfo>& sweep_kind_registry() {
  static const std::vector<SweepKindInfo> kinds = {
      {"index",
       "M maps of random points, each uniform in its own unit cube (the paper's Figure 7), "
       "indexed by one back end and queried for k nearest neighbours",
       make_index_sweep},
      {"scene",
       "the photon pipeline on a scene (trace, partition, maps, estimate or precomputed "
       "lookup) at surface points, scored against brute force over the same photons and, "
       "given a reference file, against path-traced irradiance",
       make_scene_sweep},
      {"cachesim",
       "the index kind's balance or lookup kernel under valgrind's cachegrind with simulated "
       "caches (pmlab-cache-kernel beside pmlab, or PMLAB_CACHE_KERNEL; valgrind on PATH, or "
       "PMLAB_VALGRIND); every parameter is a build parameter and repetitions is ignored: the "
       "counts are deterministic, each point is simulated once",
       make_cachesim_sweep},
  };
  return kinds;
}

}  // namespace pmlab
