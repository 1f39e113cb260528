// Distributed maps at N = 2, 3 in one process (tests/thread_comm.h: a rank
// a thread): the answers rank 0 gets and the image it gathers are the
// one-process ones, bit for bit, and the maps are spread over the ranks.
#include <gtest/gtest.h>

#include <cstring>

#include "photon/distributed_render.h"
#include "photon/pipeline.h"
#include "photon/query_answer.h"
#include "photon/query_routing.h"
#include "photon/surface_queries.h"
#include "scene/camera.h"
#include "thread_comm.h"

namespace pmlab {
namespace {

struct Outcome {
  std::vector<Estimate> answers;
  Image image;
  uint64_t owned = 0, maps = 0;
};

PipelineParams room_params(MapMode mode, bool precompute) {
  PipelineParams params;
  params.scene = "room";
  params.trace.photons = 15000;
  params.maps.mode = mode;
  params.maps.min_photons = 300;
  params.precompute = precompute;
  return params;
}

IrradianceLookup lookup_of(const Pipeline& p) {
  return [&p](const SurfacePoint& x) {
    EstimateScratch s;
    QueryStats st;
    return answer_query(*p.estimator, p.precomputed.get(), {x.position, x.normal, x.polygon}, s, st)
        .irradiance;
  };
}

RenderParams small_image() {
  RenderParams rp;
  rp.width = 21, rp.height = 13, rp.samples = 2, rp.final_gather = 2;
  return rp;
}

TEST(DistributedMapsRanks, AnswersAndImageOfOneProcessAtTwoAndThreeRanks) {
  for (MapMode mode : {MapMode::topology, MapMode::automatic, MapMode::merged})
    for (bool precompute : {false, true}) {
      SCOPED_TRACE(std::string(map_mode_name(mode)) + (precompute ? ", precomputed" : ""));
      PipelineParams params = room_params(mode, precompute);
      std::unique_ptr<Pipeline> one = load_stage(params);
      trace_stage(*one, params, "--photons");
      map_stages(*one, params);
      const std::vector<SurfaceQuery> queries = sample_surface_queries(one->scene.mesh, 200, 5);
      QueryStats stats;
      const std::vector<Estimate> want =
          answer_queries(*one->estimator, one->precomputed.get(), queries, stats, "test");
      const Camera camera = default_camera(one->scene);
      const RenderParams rp = small_image();
      const Image image = render(one->scene.mesh, *one->embree, camera, rp, lookup_of(*one),
                                 one->maps->map_of_polygon());
      for (int ranks : {2, 3}) {
        SCOPED_TRACE(std::to_string(ranks) + " ranks");
        const std::vector<Outcome> got = test::run_ranks(ranks, [&](Comm& comm) {
          PipelineParams mine = room_params(mode, precompute);
          std::unique_ptr<Pipeline> p = load_stage(mine);
          distributed_map_stages(
              comm, *p, mine,
              trace_distributed_checked(comm, p->scene, *p->embree, mine.trace, 0, "--photons"));
          Outcome o;
          QueryStats s;
          o.answers = answer_distributed(
              comm, *p->maps, p->distributed->owner, *p->estimator, p->precomputed.get(),
              comm.rank() == 0 ? queries : std::vector<SurfaceQuery>{}, s, "test");
          const PixelRenderer renderer(p->scene.mesh, *p->embree, camera, rp,
                                       p->maps->map_of_polygon());
          const IrradianceLookup local = lookup_of(*p);
          const ResolveLookups resolve = [&](const std::vector<SurfacePoint>& points) {
            std::vector<SurfaceQuery> q;
            for (const SurfacePoint& x : points) q.push_back({x.position, x.normal, x.polygon});
            QueryStats st;
            std::vector<Rgb> e;
            for (const Estimate& a :
                 answer_distributed(comm, *p->maps, p->distributed->owner, *p->estimator,
                                    p->precomputed.get(), q, st, "test"))
              e.push_back(a.irradiance);
            return e;
          };
          o.image = render_distributed(comm, renderer, rp, resolve, 0);
          o.owned = p->distributed->mine.photons_owned;
          o.maps = p->distributed->mine.maps_owned;
          return o;
        });
        ASSERT_EQ(got[0].answers.size(), want.size());
        EXPECT_EQ(std::memcmp(got[0].answers.data(), want.data(), want.size() * sizeof(Estimate)),
                  0);
        ASSERT_EQ(got[0].image.pixels.size(), image.pixels.size());
        EXPECT_EQ(std::memcmp(got[0].image.pixels.data(), image.pixels.data(),
                              image.pixels.size() * sizeof(Rgb)),
                  0);
        uint64_t owned = 0, maps = 0;
        for (int r = 0; r < ranks; ++r) {
          owned += got[size_t(r)].owned, maps += got[size_t(r)].maps;
          if (r > 0) {
            EXPECT_TRUE(got[size_t(r)].image.pixels.empty());
          }
          if (one->maps->maps() >= size_t(ranks)) {
            EXPECT_GT(got[size_t(r)].maps, 0u);
          }
        }
        EXPECT_EQ(owned, one->maps->photons());
        EXPECT_EQ(maps, one->maps->maps());
      }
    }
}

}  // namespace
}  // namespace pmlab
