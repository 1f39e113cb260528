// The distributed tracer: its union of shares is trace_photons' result bit
// for bit, at one rank (SelfComm) and at several (ThreadComm: ranks on
// threads of this process), whatever the count, batch, seed or where the
// stop lands; and the chunks say where each share's photons go.
#include <gtest/gtest.h>

#include "base/error.h"
#include "photon/distributed_trace.h"
#include "scene/scene.h"
#include "thread_comm.h"
#include "trace_checks.h"

namespace pmlab {
namespace {

TraceParams params_for(size_t photons, uint32_t batch, uint64_t seed,
                       MapKind map = MapKind::indirect) {
  TraceParams p;
  p.photons = photons;
  p.batch = batch;
  p.seed = seed;
  p.map = map;
  return p;
}

// The share's bookkeeping: chunks in order, tiling its photons, and
// inside the run's; its local counts a part of the run's.
void expect_consistent(const TracedShare& share) {
  size_t begin = 0;
  uint64_t first = 0;
  for (const PhotonChunk& c : share.chunks) {
    EXPECT_EQ(c.begin, begin);
    EXPECT_GE(c.first, first);
    EXPECT_GT(c.count, 0u);
    EXPECT_LE(c.first + c.count, share.stats.stored);
    begin += c.count;
    first = c.first + c.count;
  }
  EXPECT_EQ(begin, share.photons.size());
  EXPECT_EQ(share.local.stored, share.photons.size());
  EXPECT_LE(share.local.emitted, share.stats.emitted);
  EXPECT_LE(share.local.rays, share.stats.rays);
}

// Every rank's share and the photons gathered on rank 0.
struct RankOutcome {
  TracedShare share;
  TraceResult gathered;
};

std::vector<RankOutcome> trace_on_ranks(int ranks, const Scene& scene, const EmbreeScene& embree,
                                        const TraceParams& params) {
  return test::run_ranks(ranks, [&](Comm& comm) {
    RankOutcome o;
    o.share = trace_photons_distributed(comm, scene.mesh, embree, params);
    o.gathered = gather_photons(comm, o.share, 0);
    return o;
  });
}

// The shares of all ranks against the one-process trace.
void expect_equals_one_process(const std::vector<RankOutcome>& ranks, const TraceResult& one) {
  uint64_t stored = 0, emitted = 0, rays = 0;
  std::vector<bool> covered(one.photons.size(), false);
  for (size_t r = 0; r < ranks.size(); ++r) {
    SCOPED_TRACE("rank " + std::to_string(r));
    const TracedShare& s = ranks[r].share;
    expect_consistent(s);
    test::expect_same_trace_stats(s.stats, one.stats);
    stored += s.local.stored, emitted += s.local.emitted, rays += s.local.rays;
    for (const PhotonChunk& c : s.chunks)
      for (size_t i = 0; i < c.count; ++i) {
        ASSERT_LT(c.first + i, one.photons.size());
        EXPECT_FALSE(covered[c.first + i]) << "photon " << c.first + i << " twice";
        covered[c.first + i] = true;
        EXPECT_EQ(std::memcmp(&s.photons[c.begin + i], &one.photons[c.first + i], sizeof(Photon)),
                  0)
            << "photon " << c.first + i;
      }
    test::expect_same_trace_stats(ranks[r].gathered.stats, one.stats);
    if (r == 0)
      EXPECT_TRUE(test::same_photons(ranks[r].gathered.photons, one.photons));
    else
      EXPECT_TRUE(ranks[r].gathered.photons.empty());
  }
  EXPECT_EQ(stored, one.stats.stored);
  EXPECT_EQ(emitted, one.stats.emitted);
  EXPECT_EQ(rays, one.stats.rays);
}

TEST(DistributedTrace, OneRankEqualsTracePhotons) {
  const Scene scene = load_scene("room");
  const EmbreeScene embree(scene.mesh);
  for (const size_t photons : {1, 7, 1000, 30000})
    for (const uint32_t batch : {1u, 64u, 1024u})
      for (const uint64_t seed : {1u, 5u}) {
        SCOPED_TRACE(std::to_string(photons) + " photons, batch " + std::to_string(batch) +
                     ", seed " + std::to_string(seed));
        const TraceParams params = params_for(photons, batch, seed);
        const TraceResult one = trace_photons(scene.mesh, embree, params);
        SelfComm comm;
        TracedShare share = trace_photons_distributed(comm, scene.mesh, embree, params);
        EXPECT_TRUE(test::same_photons(share.photons, one.photons));
        test::expect_same_trace_stats(share.stats, one.stats);
        test::expect_same_trace_stats(share.local, one.stats);
        expect_consistent(share);
        ASSERT_FALSE(share.chunks.empty());
        EXPECT_EQ(share.chunks.front().first, 0u);
        const TraceResult gathered = gather_photons(comm, share, 0);
        EXPECT_TRUE(test::same_photons(gathered.photons, one.photons));
        test::expect_same_trace_stats(gathered.stats, one.stats);
      }
}

TEST(DistributedTrace, SeveralRanksEqualTracePhotonsWhereverTheStopLands) {
  const Scene scene = load_scene("cornell");
  const EmbreeScene embree(scene.mesh);
  // Small counts against the probe round (4 batches a rank) put the stop in
  // the first, a middle or the last rank's piece; larger ones need rounds.
  std::vector<int> stop_ranks;
  for (const int ranks : {2, 3})
    for (const size_t photons : {1, 7, 100, 700, 2000, 20000})
      for (const uint64_t seed : {1u, 2u})
        for (const MapKind map : {MapKind::indirect, MapKind::global}) {
          SCOPED_TRACE(std::to_string(ranks) + " ranks, " + std::to_string(photons) +
                       " photons, seed " + std::to_string(seed) + ", " + map_kind_name(map));
          const TraceParams params = params_for(photons, 64, seed, map);
          const TraceResult one = trace_photons(scene.mesh, embree, params);
          const std::vector<RankOutcome> outcome = trace_on_ranks(ranks, scene, embree, params);
          expect_equals_one_process(outcome, one);
          // The rank whose piece holds the last photon.
          for (int r = 0; r < ranks; ++r)
            for (const PhotonChunk& c : outcome[size_t(r)].share.chunks)
              if (c.first + c.count == one.stats.stored) stop_ranks.push_back(r);
        }
  // The cases above did cover stops in several ranks' pieces.
  EXPECT_NE(std::count(stop_ranks.begin(), stop_ranks.end(), 0), 0);
  EXPECT_NE(std::count(stop_ranks.begin(), stop_ranks.end(), 1), 0);
  EXPECT_NE(std::count(stop_ranks.begin(), stop_ranks.end(), 2), 0);
}

TEST(DistributedTrace, SharesAreBalancedInPaths) {
  const Scene scene = load_scene("room");
  const EmbreeScene embree(scene.mesh);
  const TraceParams params = params_for(50000, 256, 3);
  const std::vector<RankOutcome> outcome = trace_on_ranks(2, scene, embree, params);
  expect_equals_one_process(outcome, trace_photons(scene.mesh, embree, params));
  const double a = double(outcome[0].share.local.emitted),
               b = double(outcome[1].share.local.emitted);
  // Equal pieces each round; the last round's cut makes the difference.
  EXPECT_GT(std::min(a, b) / std::max(a, b), 0.9);
}

TEST(DistributedTrace, BarrenLightsThrowOnEveryRank) {
  // A light facing away from the only other polygon stores nothing.
  const Scene scene = load_scene("furnace:le=1,rho=0");
  const EmbreeScene embree(scene.mesh);
  TraceParams params = params_for(10, 1024, 1);
  EXPECT_THROW(trace_photons(scene.mesh, embree, params), InputError);
  std::vector<int> threw(2, 0);
  EXPECT_THROW(test::run_ranks(2,
                               [&](Comm& comm) {
                                 try {
                                   trace_photons_distributed(comm, scene.mesh, embree, params);
                                 } catch (const InputError&) {
                                   threw[size_t(comm.rank())] = 1;
                                   throw;
                                 }
                                 return 0;
                               }),
               InputError);
  EXPECT_EQ(threw, (std::vector<int>{1, 1}));
}

TEST(DistributedTrace, BadParamsThrowAsTracePhotons) {
  const Scene scene = load_scene("cornell");
  const EmbreeScene embree(scene.mesh);
  SelfComm comm;
  EXPECT_THROW(trace_photons_distributed(comm, scene.mesh, embree, params_for(0, 64, 1)),
               ParamError);
  EXPECT_THROW(trace_photons_distributed(comm, scene.mesh, embree, params_for(10, 0, 1)),
               ParamError);
}

}  // namespace
}  // namespace pmlab
