// STAND-IN (branch mpi-maps): every rank traces all the photons and keeps
// the global indices [r n / N, (r + 1) n / N) as one chunk. The real
// distributed tracer (on main) replaces this file at the merge.
#include "photon/distributed_trace.h"

#include <stdexcept>

namespace pmlab {

TracedShare trace_photons_distributed(Comm& comm, const Mesh& mesh, const EmbreeScene& scene,
                                      const TraceParams& params) {
  TraceResult all = trace_photons(mesh, scene, params);
  const size_t n = all.photons.size(), r = size_t(comm.rank()), N = size_t(comm.size());
  const size_t begin = r * n / N, end = (r + 1) * n / N;
  TracedShare share;
  share.photons.assign(all.photons.begin() + long(begin), all.photons.begin() + long(end));
  share.chunks.push_back({begin, 0, end - begin});
  share.stats = all.stats;
  share.local = all.stats;
  share.local.stored = end - begin;
  return share;
}

TraceResult gather_photons(Comm&, TracedShare, int) {
  throw std::logic_error("gather_photons: not in the stand-in");
}

}  // namespace pmlab
