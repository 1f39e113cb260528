// Distributed photon maps in one process (issue 18): the assignment of maps
// to ranks, the owned maps a rank fills equal to one process's, and the
// distributed path at N = 1 (SelfComm) giving the one-process answers and
// image. tests/python/test_mpi_maps.py runs it at N = 1, 2, 3 under mpirun.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>

#include "base/comm.h"
#include "base/rng.h"
#include "photon/distributed_render.h"
#include "photon/map_assignment.h"
#include "photon/photon_exchange.h"
#include "photon/pipeline.h"
#include "photon/query_answer.h"
#include "photon/query_routing.h"
#include "photon/surface_queries.h"
#include "scene/camera.h"

namespace pmlab {
namespace {

TEST(AssignMaps, LargestFirstEachToTheLeastLoadedRankTiesToTheLowest) {
  // Order 1 (9), 3 (9), 0 (5), 2 (3), 4 (1): 1 -> 0, 3 -> 1, 0 -> 0 (9 + 5),
  // 2 -> 1 (9 + 3), 4 -> 1 (12 < 14).
  EXPECT_EQ(assign_maps({5, 9, 3, 9, 1}, 2), (std::vector<int>{0, 0, 1, 1, 1}));
  EXPECT_EQ(assign_maps({5, 9, 3}, 1), (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(assign_maps({2, 7}, 4), (std::vector<int>{1, 0}));  // ranks 2, 3 own none
  EXPECT_EQ(assign_maps({4, 4, 4, 4}, 2), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_TRUE(assign_maps({}, 3).empty());
  EXPECT_THROW(assign_maps({1}, 0), std::invalid_argument);
}

TEST(AssignMaps, BalancedWithinTheLargestMapAndDeterministic) {
  Rng rng(3, 0);
  for (int trial = 0; trial < 50; ++trial) {
    const int ranks = 1 + trial % 7;
    std::vector<uint64_t> maps(size_t(1 + trial * 3));
    for (uint64_t& m : maps) m = uint64_t(1 + rng.uniform() * 1000 * (1 + trial % 3));
    const std::vector<int> owner = assign_maps(maps, ranks);
    EXPECT_EQ(owner, assign_maps(maps, ranks));
    const std::vector<uint64_t> load = photons_per_rank(maps, owner, ranks);
    EXPECT_EQ(std::accumulate(load.begin(), load.end(), uint64_t(0)),
              std::accumulate(maps.begin(), maps.end(), uint64_t(0)));
    // Greedy largest-first: the rank that got the last map had the least load then.
    const uint64_t largest = *std::max_element(maps.begin(), maps.end());
    EXPECT_LE(
        *std::max_element(load.begin(), load.end()) - *std::min_element(load.begin(), load.end()),
        largest);
  }
}

struct Room {
  Scene scene = load_scene("room");
  EmbreeScene embree{scene.mesh};
  TraceResult traced;
  Partition partition;
  Room() {
    TraceParams tp;
    tp.photons = 20000;
    traced = trace_photons(scene.mesh, embree, tp);
    partition = partition_stage(scene.mesh, {});
  }
};

const Room& room() {
  static const Room r;
  return r;
}

void expect_same_map(const PhotonMap& a, const PhotonMap& b) {
  ASSERT_EQ(a.size(), b.size());
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
  };
  EXPECT_TRUE(same(a.positions, b.positions));
  EXPECT_TRUE(same(a.power, b.power));
  EXPECT_TRUE(same(a.direction, b.direction));
  EXPECT_TRUE(same(a.photon, b.photon));
  EXPECT_TRUE(same(a.polygon, b.polygon));
  EXPECT_EQ(a.shared, b.shared);
  ASSERT_TRUE(a.index && b.index);
  EXPECT_EQ(a.index->memory_bytes(), b.index->memory_bytes());
}

// Each of N ranks' maps, filled from only their photons (in tracer order,
// with their tracer indices), equals the one-process map.
TEST(DistributedMaps, OwnedMapsFilledFromTheirPhotonsEqualTheOneProcessMaps) {
  const Room& r = room();
  for (MapMode mode : {MapMode::topology, MapMode::automatic}) {
    MapSetParams params;
    params.mode = mode;
    params.min_photons = 300;
    const PhotonMapSet one(r.traced.photons, r.partition.map_of_polygon, r.partition.maps, params);
    const std::vector<uint64_t> count =
        PhotonMapSet::count_photons(r.traced.photons, r.partition.map_of_polygon, r.partition.maps);
    for (int ranks : {1, 2, 3, 5}) {
      SCOPED_TRACE(std::string(map_mode_name(mode)) + ", " + std::to_string(ranks) + " ranks");
      const std::vector<int> owner = assign_maps(one.planned_photons(), ranks);
      size_t filled = 0;
      for (int rank = 0; rank < ranks; ++rank) {
        PhotonMapSet set(count, r.partition.map_of_polygon, params);
        ASSERT_EQ(set.maps(), one.maps());
        EXPECT_EQ(set.map_of_polygon(), one.map_of_polygon());
        EXPECT_EQ(set.auto_choice().reason, one.auto_choice().reason);
        std::vector<Photon> photons;
        std::vector<uint32_t> index;
        std::vector<uint8_t> mine(set.maps());
        for (size_t m = 0; m < mine.size(); ++m) mine[m] = owner[m] == rank;
        for (size_t i = 0; i < r.traced.photons.size(); ++i)
          if (mine[size_t(set.map_of(r.traced.photons[i].polygon))])
            photons.push_back(r.traced.photons[i]), index.push_back(uint32_t(i));
        set.fill(photons, index, mine);
        for (size_t m = 0; m < set.maps(); ++m)
          if (mine[m]) {
            expect_same_map(set.map(m), one.map(m));
            ++filled;
          } else {
            EXPECT_EQ(set.map(m).size(), 0u);
            EXPECT_FALSE(set.map(m).index);
          }
      }
      EXPECT_EQ(filled, one.maps());
    }
  }
}

TEST(DistributedMaps, FillRefusesAnOwnedMapWithoutItsPhotons) {
  const Room& r = room();
  const std::vector<uint64_t> count =
      PhotonMapSet::count_photons(r.traced.photons, r.partition.map_of_polygon, r.partition.maps);
  PhotonMapSet set(count, r.partition.map_of_polygon, {});
  std::vector<Photon> half(r.traced.photons.begin(),
                           r.traced.photons.begin() + long(r.traced.photons.size() / 2));
  EXPECT_THROW(set.fill(half), std::logic_error);
}

TEST(PhotonExchange, OneRankKeepsEveryPhotonInTracerOrder) {
  const Room& r = room();
  SelfComm self;
  const TracedShare share = share_of(self, r.traced);
  PhotonMapSet set(
      PhotonMapSet::count_photons(r.traced.photons, r.partition.map_of_polygon, r.partition.maps),
      r.partition.map_of_polygon, {});
  const OwnedPhotons owned =
      exchange_photons(self, share, set.map_of_polygon(), assign_maps(set.planned_photons(), 1));
  ASSERT_EQ(owned.photons.size(), r.traced.photons.size());
  EXPECT_EQ(owned.received, 0u);
  EXPECT_EQ(std::memcmp(owned.photons.data(), r.traced.photons.data(),
                        owned.photons.size() * sizeof(Photon)),
            0);
  EXPECT_TRUE(owned.tracer_index.empty());  // 0, 1, ...: nothing moved

  // Chunks away from their global indices (a rank's later round): the
  // general path, every index sent along and merged back.
  TracedShare split = share;
  const size_t half = r.traced.photons.size() / 2;
  split.photons.insert(split.photons.begin(), Photon{});  // a row before the chunks
  split.chunks = {{0, 1, half}, {half, 1 + half, r.traced.photons.size() - half}};
  split.stats = share.stats;
  const OwnedPhotons merged =
      exchange_photons(self, split, set.map_of_polygon(), assign_maps(set.planned_photons(), 1));
  ASSERT_EQ(merged.tracer_index.size(), r.traced.photons.size());
  for (size_t i = 0; i < merged.tracer_index.size(); ++i) ASSERT_EQ(merged.tracer_index[i], i);
  EXPECT_EQ(std::memcmp(merged.photons.data(), r.traced.photons.data(),
                        merged.photons.size() * sizeof(Photon)),
            0);
}

bool same_bits(const Estimate& a, const Estimate& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// The distributed pipeline on SelfComm: the answers and the image of one process.
TEST(DistributedMaps, OneRankGivesTheOneProcessAnswersAndImage) {
  for (MapMode mode : {MapMode::topology, MapMode::automatic, MapMode::merged})
    for (bool precompute : {false, true}) {
      SCOPED_TRACE(std::string(map_mode_name(mode)) + (precompute ? ", precomputed" : ""));
      PipelineParams params;
      params.scene = "room";
      params.trace.photons = 20000;
      params.maps.mode = mode;
      params.maps.min_photons = 300;
      params.precompute = precompute;
      std::unique_ptr<Pipeline> one = load_stage(params);
      trace_stage(*one, params, "--photons");
      map_stages(*one, params);
      std::unique_ptr<Pipeline> dist = load_stage(params);
      SelfComm self;
      distributed_map_stages(self, *dist, params,
                             trace_distributed_checked(self, dist->scene, *dist->embree,
                                                       params.trace, 0, "--photons"));
      ASSERT_TRUE(dist->distributed);
      EXPECT_EQ(dist->distributed->mine.photons_owned, one->maps->photons());
      EXPECT_EQ(dist->figures.index_bytes, one->figures.index_bytes);
      EXPECT_EQ(dist->figures.precomputed, one->figures.precomputed);

      const std::vector<SurfaceQuery> queries = sample_surface_queries(one->scene.mesh, 300, 5);
      QueryStats s1, s2;
      const std::vector<Estimate> a =
          answer_queries(*one->estimator, one->precomputed.get(), queries, s1, "test");
      const std::vector<Estimate> b =
          answer_distributed(self, *dist->maps, dist->distributed->owner, *dist->estimator,
                             dist->precomputed.get(), queries, s2, "test");
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same_bits(a[i], b[i])) << i;
      EXPECT_EQ(s1.nodes_visited, s2.nodes_visited);
      size_t nonzero = 0;
      for (const Estimate& e : a) nonzero += e.irradiance.r > 0;
      EXPECT_GT(nonzero, a.size() / 2);  // the comparison compares something

      RenderParams rp;
      rp.width = 24, rp.height = 17, rp.samples = 2, rp.final_gather = 2;
      const Camera camera = default_camera(one->scene);
      auto lookup = [](const Pipeline& p) {
        return [&p](const SurfacePoint& x) {
          EstimateScratch s;
          QueryStats st;
          return answer_query(*p.estimator, p.precomputed.get(), {x.position, x.normal, x.polygon},
                              s, st)
              .irradiance;
        };
      };
      const Image want = render(one->scene.mesh, *one->embree, camera, rp, lookup(*one),
                                one->maps->map_of_polygon());
      const PixelRenderer renderer(dist->scene.mesh, *dist->embree, camera, rp,
                                   dist->maps->map_of_polygon());
      const IrradianceLookup dl = lookup(*dist);
      const ResolveLookups resolve = [&](const std::vector<SurfacePoint>& points) {
        std::vector<Rgb> e;
        for (const SurfacePoint& p : points) e.push_back(dl(p));
        return e;
      };
      const Image got = render_distributed(self, renderer, rp, resolve, 0);
      ASSERT_EQ(got.pixels.size(), want.pixels.size());
      EXPECT_EQ(
          std::memcmp(got.pixels.data(), want.pixels.data(), want.pixels.size() * sizeof(Rgb)), 0);
    }
}

}  // namespace
}  // namespace pmlab
