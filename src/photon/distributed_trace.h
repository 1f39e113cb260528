// The photon tracer over the ranks of a run (base/comm.h): each rank traces
// a share of the paths, and the union of the shares is trace_photons'
// result bit for bit (docs/pipeline.md, "Distributed tracing").
//
// Rounds: a round is a range of paths split into N contiguous pieces, rank r
// tracing piece r with PhotonPaths (the batch pipeline, TBB on its cores),
// each stopping early only where its own photons alone complete the count.
// The ranks then exchange their pieces' stored counts and all find the
// first piece that completes the count; the rank holding it cuts it at the
// path that does (tracing again the one batch that contains it, from the
// per-batch counts), and later pieces are dropped. emitted is the cut path
// + 1. Rounds are sized from the stored-per-path rate seen so far: a probe,
// then a round that should fall just short, then one that should just
// finish. The result depends on none of N, the threads, the round sizes or
// `batch`: path i always draws from Rng(seed, i).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/comm.h"
#include "photon/photon_tracer.h"

namespace pmlab {

// A run of consecutive photons of the one-process order held by this rank.
struct PhotonChunk {
  uint64_t first = 0;           // global index (one-process path order) of its first photon
  size_t begin = 0, count = 0;  // its photons in TracedShare::photons
};

struct TracedShare {
  std::vector<Photon> photons;      // this rank's, chunk after chunk
  std::vector<PhotonChunk> chunks;  // increasing `first`, and begin
  TraceStats stats;  // the whole run's, identical on every rank (emitted, stored, rays,
                     // ... as the one-process trace reports them; seconds: this rank's wall)
  TraceStats local;  // this rank's share (emitted: the paths it traced)
};

// Each rank traces its share of the paths from the same per-path streams Rng(seed, i);
// the union of the shares is the one-process trace_photons result bit for bit (powers
// scaled by the global 1/emitted the same way). At N = 1 (SelfComm) it equals
// trace_photons. Throws as trace_photons on every rank alike (the barren-paths InputError
// is a collective decision too).
TracedShare trace_photons_distributed(Comm& comm, const Mesh& mesh, const EmbreeScene& scene,
                                      const TraceParams& params);

// The photons on `root` in path order: there, the one-process TraceResult (photons and
// stats); elsewhere photons empty, stats the same.
TraceResult gather_photons(Comm& comm, TracedShare share, int root);

}  // namespace pmlab
