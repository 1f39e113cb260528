#include "photon/precompute.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "base/error.h"
#include "base/progress.h"
#include "indexes/build_indexes.h"
#include "indexes/registry.h"

namespace pmlab {

namespace {

// Shared maps: how many nearest candidates the normal test looks through,
// first and at most.
constexpr size_t kFirstCandidates = 8, kMaxCandidates = 128;

}  // namespace

void validate(const PrecomputeParams& p) {
  if (p.stride < 1) throw ParamError("stride", " must be at least 1");
}

size_t PrecomputedIrradiance::payload_bytes(bool shared) {
  return sizeof(Vec3f) + sizeof(Rgb) + (shared ? sizeof(Vec3f) : 0);
}

PrecomputedIrradiance::PrecomputedIrradiance(const IrradianceEstimator& estimator, const Mesh& mesh,
                                             const PrecomputeParams& params)
    : maps_(estimator.maps()),
      mesh_(mesh),
      params_(params),
      r2max_(estimator.params().max_dist * estimator.params().max_dist),
      normal_cos_(estimator.params().normal_cos),
      pre_(maps_.maps()) {
  validate(params_);
  // Every stride-th photon of the tracer's list, as (map, row, slot), so
  // that one parallel loop spreads the estimates over the cores whatever the
  // maps' sizes. The maps hold their photons in Morton order
  // (photon_map_set.h), so in row order consecutive searches share the
  // tree's cache lines, and the precomputed photons, in the same order, are
  // near in memory when near in space.
  struct Task {
    uint32_t map, row, slot;
  };
  std::vector<Task> tasks;
  for (uint32_t m = 0; m < maps_.maps(); ++m) {
    const PhotonMap& map = maps_.map(m);
    uint32_t slots = 0;
    for (uint32_t row = 0; row < map.size(); ++row)
      if (map.photon[row] % params_.stride == 0) tasks.push_back({m, row, slots++});
    pre_[m].positions.resize(slots);
    pre_[m].irradiance.resize(slots);
    if (map.shared) pre_[m].normal.resize(slots);
  }

  struct Local {
    EstimateScratch scratch;
    QueryStats stats;
  };
  tbb::enumerable_thread_specific<Local> locals;
  Progress progress("precompute", tasks.size(), "photons");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tasks.size(), 256),
                    [&](const tbb::blocked_range<size_t>& range) {
                      Local& local = locals.local();
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        const Task& t = tasks[i];
                        const PhotonMap& map = maps_.map(t.map);
                        // The front side's irradiance, as every query asks (docs/design.md).
                        SurfaceQuery q{map.positions[t.row],
                                       Vec3f(mesh.normals[map.polygon[t.row]]), map.polygon[t.row]};
                        PrecomputedMap& pre = pre_[t.map];
                        pre.positions[t.slot] = q.position;
                        pre.irradiance[t.slot] =
                            estimator.estimate(q, local.scratch, local.stats).irradiance;
                        if (map.shared) pre.normal[t.slot] = q.normal;
                      }
                      progress.add(range.size());
                    });
  progress.finish();
  for (const Local& local : locals) estimate_stats_ += local.stats;

  std::vector<IndexBuild> builds;
  for (PrecomputedMap& pre : pre_) {
    pre.index = make_index(maps_.params().index);
    builds.push_back({pre.index.get(), pre.positions.data(), pre.size()});
  }
  build_indexes(builds);
}

PrecomputedLookup PrecomputedIrradiance::lookup(const SurfaceQuery& q, std::vector<Neighbor>& found,
                                                QueryStats& stats) const {
  PrecomputedLookup result;
  const int m = q.polygon < maps_.map_of_polygon().size() ? maps_.map_of(q.polygon) : -1;
  if (m < 0) return result;
  const PrecomputedMap& pre = pre_[size_t(m)];
  if (!maps_.map(size_t(m)).shared) {
    // No normal is stored: the polygon's own says which side was precomputed.
    if (!(dot(q.normal, Vec3f(mesh_.normals[q.polygon])) > 0)) return result;
    pre.index->knn(q.position, 1, r2max_, found, stats);
    if (found.empty()) return result;
    return {pre.irradiance[found[0].id], true, found[0].dist2};
  }
  // The nearest whose normal is close enough; widen the candidates when the
  // nearest ones all face elsewhere (a corner, the other side of a wall).
  for (size_t k = kFirstCandidates;; k *= 4) {
    pre.index->knn(q.position, k, r2max_, found, stats);
    const Neighbor* best = nullptr;
    for (const Neighbor& nb : found)
      if (dot(pre.normal[nb.id], q.normal) >= normal_cos_ &&
          (!best || nb.dist2 < best->dist2 || (nb.dist2 == best->dist2 && nb.id < best->id)))
        best = &nb;
    if (best) return {pre.irradiance[best->id], true, best->dist2};
    if (found.size() < k || k >= kMaxCandidates) return result;
  }
}

size_t PrecomputedIrradiance::count() const {
  size_t n = 0;
  for (const PrecomputedMap& p : pre_) n += p.size();
  return n;
}

size_t PrecomputedIrradiance::index_bytes() const {
  size_t n = 0;
  for (const PrecomputedMap& p : pre_) n += p.index ? p.index->memory_bytes() : 0;
  return n;
}

size_t PrecomputedIrradiance::payload_bytes() const {
  size_t n = 0;
  for (size_t m = 0; m < pre_.size(); ++m) n += pre_[m].size() * payload_bytes(maps_.map(m).shared);
  return n;
}

}  // namespace pmlab
