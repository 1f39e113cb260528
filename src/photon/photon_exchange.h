// A distributed run's photons sent to the ranks that own their maps (one
// all_to_all), and put back in the one-process order there, so that each
// owned map is gathered, Morton-ordered and balanced as in one process.
#pragma once

#include <cstdint>
#include <vector>

#include "base/comm.h"
#include "photon/distributed_trace.h"
#include "photon/photon.h"
#include "photon/photon_tracer.h"

namespace pmlab {

struct OwnedPhotons {
  std::vector<Photon> photons;  // of the maps this rank owns, in tracer order
  // Each one's global index, increasing; empty when they are the run's
  // photons 0, 1, ... (one rank: nothing moved).
  std::vector<uint32_t> tracer_index;
  uint64_t received = 0;  // of them, those that came from other ranks
};

// Sends each photon of `share` to owner[map_of_polygon[its polygon]] and
// merges what arrives from every rank by global index (each rank sends its
// own in increasing order, so an N-way merge). Every photon must lie on a
// polygon with a map (PhotonMapSet::count_photons checked it). InputError
// when the run's photons exceed 2^32 (the maps' photon column is 32 bits).
// One rank holding the whole run in order keeps its photons as they are.
OwnedPhotons exchange_photons(Comm& comm, TracedShare share,
                              const std::vector<int32_t>& map_of_polygon,
                              const std::vector<int>& owner);

// A whole photon list (a photon file's) split as a tracer would share it:
// rank r keeps the global indices [r n / N, (r + 1) n / N) as one chunk.
TracedShare share_of(const Comm& comm, const TraceResult& all);

}  // namespace pmlab
