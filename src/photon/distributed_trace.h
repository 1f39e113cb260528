// STAND-IN (branch mpi-maps) for the distributed tracer another helper
// writes on main with exactly this interface; replaced at the merge.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/comm.h"
#include "photon/photon.h"
#include "photon/photon_tracer.h"
#include "scene/embree_scene.h"
#include "scene/mesh.h"

namespace pmlab {

struct PhotonChunk {
  uint64_t first = 0;           // global index (one-process path order) of its first photon
  size_t begin = 0, count = 0;  // its photons in TracedShare::photons
};
struct TracedShare {
  std::vector<Photon> photons;      // this rank's, chunk after chunk
  std::vector<PhotonChunk> chunks;  // increasing `first`, and begin
  TraceStats stats;                 // the whole run's, identical on every rank
  TraceStats local;                 // this rank's share
};
TracedShare trace_photons_distributed(Comm& comm, const Mesh& mesh, const EmbreeScene& scene,
                                      const TraceParams& params);
TraceResult gather_photons(Comm& comm, TracedShare share, int root);

}  // namespace pmlab
