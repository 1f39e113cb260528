// Kind `scene`: the photon pipeline on a scene (trace, partition, maps,
// estimate or precomputed lookup) at surface query points, with the error
// against brute-force references over the same photons and, given a
// `reference` file (pmlab reference), against path-traced irradiance. The
// parameters, timings and figures are declared below and shown by
// `pmlab sweep --describe scene`.
//
// Query points: those of the reference file, or `queries` points uniform by
// area over the triangles of the non-emitting, non-degenerate polygons,
// drawn from the fixed stream Rng(kSurfaceQuerySeed, 0), each with its
// polygon's front normal (sample_surface_queries, photon/surface_queries.h).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "accuracy/error_metrics.h"
#include "accuracy/reference_file.h"
#include "base/error.h"
#include "base/memory_budget.h"
#include "base/stopwatch.h"
#include "indexes/registry.h"
#include "photon/irradiance.h"
#include "photon/map_merge.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "photon/photon_tracer.h"
#include "photon/pipeline.h"
#include "photon/precompute.h"
#include "photon/surface_queries.h"
#include "scene/edge_table.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "study/scene_param.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

// One grid point: the pipeline's parameters (the table binds its keys to
// PipelineParams' fields; scene_options stay the defaults) and the kind's own.
struct ScenePoint : PipelineParams, SweepCommon {
  std::optional<std::string> index_query;
  size_t queries = 1000;
  std::optional<std::string> reference;
  bool brute_check = true;
};

const ParamTable<ScenePoint>& scene_params() {
  using P = ParamTable<ScenePoint>;
  using S = ScenePoint;
  constexpr ParamRole build = ParamRole::build, query = ParamRole::query;
  static const P table = {
      P::repetitions(),
      P::param("scene", &S::scene, build,
               "a built-in scene, a scene file or an OBJ (as pmlab's --scene)"),
      P::param("photons", at(&S::trace, &TraceParams::photons), build,
               "stored photons to trace; traced once per scene, photons, seed and threads, and "
               "reused by the points that share them",
               sweep_default(20000)),
      P::param("seed", at(&S::trace, &TraceParams::seed), build, "of the photon paths"),
      P::param("maps", named(at(&S::maps, &MapSetParams::mode), parse_map_mode, map_mode_name),
               build,
               "single, topology, auto or merged: one photon map, or one per partition (merged: "
               "after small maps merged, rebuilt for each k)"),
      P::param("alpha", at(&S::partition, &PartitionParams::alpha_deg), build,
               "the partition's crease angle in degrees, in [0, 180]"),
      P::param("seams", at(&S::partition, &PartitionParams::seams), build,
               "also connect boundary edges that overlap along a line"),
      P::param("min_photons", at(&S::maps, &MapSetParams::min_photons), build,
               "auto: a partition with fewer photons goes to one shared map"),
      P::param("merge_below", at(&S::maps, &MapSetParams::merge_below), build,
               "merged: a map with fewer than ceil(merge_below * k) photons merges into a "
               "neighbour across its smallest crease (>= 0)"),
      P::param("index", at(&S::maps, &MapSetParams::index), build,
               "the maps' back end, a registry spec"),
      P::threads(),
      P::param("index_query", &S::index_query, query,
               "query parameters of the back end in spec form, e.g. flann-kdtree:checks=64"),
      P::param("k", at(&S::estimate, &EstimateParams::k), query, "photons per estimate"),
      P::param(
          "max_dist",
          none_is(at(&S::estimate, &EstimateParams::max_dist), 0.0f, " must be > 0 or \"none\""),
          query, "search radius (none: 5 % of the scene's bounding-box diagonal)"),
      P::param("area",
               named(at(&S::estimate, &EstimateParams::area), parse_area_method, area_method_name),
               query,
               "disc, hull or surface: the area the k photons are spread over (surface: the "
               "map's polygons inside the search ball)"),
      P::param("disc", at(&S::estimate, &EstimateParams::disc), query,
               "shared maps: photons farther than disc * r from the tangent plane are dropped "
               "(> 0)"),
      P::param("precompute", &S::precompute, query,
               "Christensen's precomputed irradiance at every stride-th photon, looked up "
               "instead of estimated"),
      P::param("stride", at(&S::precomputation, &PrecomputeParams::stride), query,
               "precompute at every stride-th photon"),
      P::param("normal_cos", at(&S::estimate, &EstimateParams::normal_cos), query,
               "shared maps: the least n . n_query of a precomputed photon answering, and with "
               "area = surface of a polygon whose photons and area count"),
      P::param("queries", &S::queries, query,
               "surface points uniform by area over the non-emitting polygons, fixed seed, front "
               "normals"),
      P::param("reference", &S::reference, query,
               "a file of pmlab reference: its points are the queries (queries is ignored), and "
               "the err_ figures are filled"),
      P::param("brute_check", &S::brute_check, query,
               "the rel_rmse figures, which cost a brute-force search per query (false leaves "
               "them empty)"),
  };
  return table;
}

struct SceneTimings {
  std::vector<double> trace, partition, balance, precompute, estimate;
};

const TimingTable<SceneTimings>& scene_timings() {
  using T = SceneTimings;
  static const TimingTable<T> table = {
      {"trace", &T::trace,
       "traced once per scene, photons, seed and threads, reused by the points that share "
       "them: its one time is the median, min and max"},
      {"partition", &T::partition,
       "the partition of the polygons (merged: and the merge, again for each k)"},
      {"balance", &T::balance, "building the map set's indexes"},
      {"precompute", &T::precompute,
       "Christensen's precomputation, every stride-th photon (empty without precompute)"},
      {"estimate", &T::estimate, "mean seconds per query: the estimate, or the precomputed lookup"},
  };
  return table;
}

// Against the reference file (empty without one; accuracy/error_metrics.h,
// luminance): over all points, then rel_rmse and rel_bias per region.
struct SceneFigures {
  std::optional<double> rel_rmse, rel_rmse_single, mean_e, map_count, largest_map, bytes_per_photon;
  std::optional<double> err_rmse, err_rel_rmse, err_bias, err_rel_bias, err_p95, err_bad,
      err_ref_limited, err_ref_se;
  std::optional<double> err_rel_rmse_interior, err_rel_rmse_crease, err_rel_rmse_boundary,
      err_rel_bias_interior, err_rel_bias_crease, err_rel_bias_boundary;
};

const FigureTable<SceneFigures>& scene_figures() {
  using F = SceneFigures;
  static const FigureTable<F> table = {
      {"rel_rmse", &F::rel_rmse,
       "RMS of e_g minus the same photons' estimate with brute in the same maps mode, over the "
       "mean of the latter"},
      {"rel_rmse_single", &F::rel_rmse_single,
       "the same against brute in single mode: topology's difference from the usual method"},
      {"mean_e", &F::mean_e, "mean e_g"},
      {"map_count", &F::map_count, "photon maps built"},
      {"largest_map", &F::largest_map, "the largest map's photons"},
      {"bytes_per_photon", &F::bytes_per_photon, "index + payload of the maps"},
      {"err_rmse", &F::err_rmse, "against the reference (luminance; empty without one)"},
      {"err_rel_rmse", &F::err_rel_rmse, "err_rmse over the reference's mean"},
      {"err_bias", &F::err_bias, "signed"},
      {"err_rel_bias", &F::err_rel_bias, "err_bias over the reference's mean"},
      {"err_p95", &F::err_p95, "95th-percentile relative error"},
      {"err_bad", &F::err_bad, "NaN, Inf or negative estimates"},
      {"err_ref_limited", &F::err_ref_limited,
       "1 when the reference's noise is more than 10 % of the measured MSE"},
      {"err_ref_se", &F::err_ref_se, "the reference's RMS standard error over its mean"},
      {"err_rel_rmse_interior", &F::err_rel_rmse_interior,
       "err_rel_rmse over the interior points (empty without such points)"},
      {"err_rel_rmse_crease", &F::err_rel_rmse_crease, "the same over the crease points"},
      {"err_rel_rmse_boundary", &F::err_rel_rmse_boundary, "the same over the boundary points"},
      {"err_rel_bias_interior", &F::err_rel_bias_interior,
       "err_rel_bias over the interior points (empty without such points)"},
      {"err_rel_bias_crease", &F::err_rel_bias_crease, "the same over the crease points"},
      {"err_rel_bias_boundary", &F::err_rel_bias_boundary, "the same over the boundary points"},
  };
  return table;
}

using SceneKind = SweepKindOf<ScenePoint, SceneTimings, SceneFigures>;

// What the points that share a scene, photon count and seed share.
struct Traced {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  TraceResult photons;
  double trace_s = 0;
  std::map<std::string, ReferenceSet> references;  // by path, read once

  const ReferenceSet& reference(const std::string& path) {
    auto it = references.find(path);
    if (it == references.end())
      it = references.emplace(path, read_reference_file(path, scene.mesh, *embree)).first;
    return it->second;
  }
};

EstimateParams estimate_params(const ScenePoint& p, const Mesh& mesh) {
  EstimateParams e = p.estimate;
  e.max_dist = resolve_max_dist(e, mesh);
  return e;
}

// Estimates at every query (in parallel); the green channel.
std::vector<double> estimates(const IrradianceEstimator& est, const std::vector<SurfaceQuery>& qs) {
  std::vector<double> e(qs.size());
  tbb::enumerable_thread_specific<EstimateScratch> scratch;
  tbb::parallel_for(size_t(0), qs.size(), [&](size_t i) {
    QueryStats stats;
    e[i] = est.estimate(qs[i], scratch.local(), stats).irradiance.g;
  });
  return e;
}

// The err_ figures.
void error_figures(const std::vector<Rgb>& e, const ReferenceSet& ref, SceneFigures& f) {
  std::vector<ErrorPoint> points(e.size());
  for (size_t i = 0; i < e.size(); ++i) points[i] = {e[i], ref.value[i], ref.se[i], ref.region[i]};
  const auto by_region = error_metrics_by_region(points);
  auto finite = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
  const ErrorMetrics& all = by_region.front().second;
  f.err_rmse = finite(all.rmse);
  f.err_rel_rmse = finite(all.rel_rmse);
  f.err_bias = finite(all.bias);
  f.err_rel_bias = finite(all.rel_bias);
  f.err_p95 = finite(all.p95_rel);
  f.err_bad = double(all.nan + all.inf + all.negative);
  f.err_ref_limited = all.rmse_reference_limited ? 1.0 : 0.0;
  f.err_ref_se = finite(all.reference_se_rms / all.reference_mean);
  const std::pair<const char*, std::optional<double> SceneFigures::*> rmse[] = {
      {"interior", &SceneFigures::err_rel_rmse_interior},
      {"crease", &SceneFigures::err_rel_rmse_crease},
      {"boundary", &SceneFigures::err_rel_rmse_boundary}};
  const std::pair<const char*, std::optional<double> SceneFigures::*> bias[] = {
      {"interior", &SceneFigures::err_rel_bias_interior},
      {"crease", &SceneFigures::err_rel_bias_crease},
      {"boundary", &SceneFigures::err_rel_bias_boundary}};
  for (const auto& [name, m] : by_region) {
    for (const auto& [region, field] : rmse)
      if (name == region) f.*field = finite(m.rel_rmse);
    for (const auto& [region, field] : bias)
      if (name == region) f.*field = finite(m.rel_bias);
  }
}

std::optional<double> rel_rmse(const std::vector<double>& e, const std::vector<double>& ref) {
  double se = 0, mean = 0;
  for (size_t i = 0; i < e.size(); ++i) se += (e[i] - ref[i]) * (e[i] - ref[i]), mean += ref[i];
  mean /= double(e.size());
  if (!(mean > 0)) return std::nullopt;
  return std::sqrt(se / double(e.size())) / mean;
}

class SceneSweepBuild : public SceneKind::Build {
 public:
  SceneSweepBuild(const ScenePoint& p, Traced& traced)
      : threads_(tbb::global_control::max_allowed_parallelism, size_t(p.threads)),
        t_(traced),
        build_(p) {
    build_maps(p.estimate.k);
  }

  SceneKind::Result run(const ScenePoint& p) override {
    const Mesh& mesh = t_.scene.mesh;
    // merged: the maps depend on k, a query parameter.
    if (merging() && merge_threshold(build_.maps.merge_below, p.estimate.k) != threshold_)
      build_maps(p.estimate.k);
    if (p.index_query)
      for (size_t m = 0; m < maps_->maps(); ++m)
        set_query_params(*maps_->map(m).index, *p.index_query);
    const ReferenceSet* ref = p.reference ? &t_.reference(*p.reference) : nullptr;
    const std::vector<SurfaceQuery> qs =
        ref ? ref->queries : sample_surface_queries(mesh, p.queries, kSurfaceQuerySeed);
    const EstimateParams ep = estimate_params(p, mesh);
    const IrradianceEstimator est(*maps_, ep, surfaces_for(*maps_, surfaces_, ep));
    const long long reps = p.repetitions;
    SceneKind::Result m;
    m.timings.trace = {t_.trace_s};
    m.timings.partition = partition_s_;
    m.timings.balance = balance_s_;

    std::unique_ptr<PrecomputedIrradiance> pre;
    if (p.precompute) {
      const PrecomputeParams pc = p.precomputation;
      for (long long r = 0; r < reps; ++r) {
        pre.reset();
        Stopwatch watch;
        pre = std::make_unique<PrecomputedIrradiance>(est, mesh, pc);
        m.timings.precompute.push_back(watch.seconds());
      }
    }
    std::vector<Rgb> e(qs.size());
    for (long long r = 0; r < reps; ++r) {
      struct Scratch {
        EstimateScratch est;
        std::vector<Neighbor> found;
        QueryStats stats;
        double seconds = 0;
      };
      tbb::enumerable_thread_specific<Scratch> scratch;
      tbb::parallel_for(tbb::blocked_range<size_t>(0, qs.size()), [&](const auto& range) {
        Scratch& s = scratch.local();
        for (size_t i = range.begin(); i != range.end(); ++i) {
          Stopwatch watch;
          const Rgb v = pre ? pre->lookup(qs[i], s.found, s.stats).irradiance
                            : est.estimate(qs[i], s.est, s.stats).irradiance;
          s.seconds += watch.seconds();
          e[i] = v;
        }
      });
      double seconds = 0;
      for (const Scratch& s : scratch) seconds += s.seconds;
      m.timings.estimate.push_back(seconds / double(qs.size()));
    }

    SceneFigures& f = m.figures;
    std::vector<double> green(e.size());
    for (size_t i = 0; i < e.size(); ++i) green[i] = e[i].g;
    if (p.brute_check) {
      f.rel_rmse = rel_rmse(green, reference(p, qs, ep, false));
      f.rel_rmse_single = rel_rmse(green, reference(p, qs, ep, true));
    }
    double mean = 0;
    for (double v : green) mean += v;
    f.mean_e = mean / double(e.size());
    size_t largest = 0;
    for (size_t i = 0; i < maps_->maps(); ++i) largest = std::max(largest, maps_->map(i).size());
    f.map_count = double(maps_->maps());
    f.largest_map = double(largest);
    if (maps_->photons())
      f.bytes_per_photon =
          double(maps_->index_bytes() + maps_->payload_bytes()) / double(maps_->photons());
    if (ref) error_figures(e, *ref, f);
    return m;
  }

 private:
  bool merging() const { return build_.maps.mode == MapMode::merged; }

  // The partition (and, merged, the merge at this k) and the maps, each
  // timed per repetition.
  void build_maps(size_t k) {
    const Mesh& mesh = t_.scene.mesh;
    partition_s_.clear(), balance_s_.clear();
    // What was made of the maps before (surfaces_for makes them again).
    surfaces_.reset(), brute_same_.reset(), brute_same_surfaces_.reset();
    for (long long r = 0; r < build_.repetitions; ++r) {
      Stopwatch partition;
      const EdgeTable edges = build_edge_table(mesh);
      partition_ = partition_polygons(mesh, edges, build_.partition);
      if (merging()) {
        PipelineParams pp = build_;
        pp.estimate.k = k;
        merged_ = merge_stage(mesh, edges, partition_, t_.photons.photons, pp);
        threshold_ = merged_.record.min_photons;
      }
      partition_s_.push_back(partition.seconds());
      maps_.reset();
      Stopwatch balance;
      maps_ = make_maps(build_.maps);
      balance_s_.push_back(balance.seconds());
    }
  }

  // The maps' surfaces for area = surface, made on first use (nullptr for
  // the other areas: a sweep of disc and hull builds none).
  const MapSurfaces* surfaces_for(const PhotonMapSet& maps, std::unique_ptr<MapSurfaces>& surfaces,
                                  const EstimateParams& ep) const {
    if (ep.area != AreaMethod::surface) return nullptr;
    if (!surfaces) surfaces = std::make_unique<MapSurfaces>(t_.scene.mesh, *t_.embree, maps);
    return surfaces.get();
  }

  std::unique_ptr<PhotonMapSet> make_maps(const MapSetParams& params) const {
    if (params.mode == MapMode::merged)
      return std::make_unique<PhotonMapSet>(t_.photons.photons, merged_.partition_of_polygon,
                                            merged_.partitions, params, merged_.merged);
    return std::make_unique<PhotonMapSet>(t_.photons.photons, partition_.map_of_polygon,
                                          partition_.maps, params);
  }

  // Brute force over the same photons, in this build's maps mode or in
  // single mode: built once (same mode: again when merged maps are rebuilt
  // for another k), its estimates cached per estimate setting.
  const std::vector<double>& reference(const ScenePoint& p, const std::vector<SurfaceQuery>& qs,
                                       const EstimateParams& ep, bool single) {
    std::unique_ptr<PhotonMapSet>& maps = single ? brute_single_ : brute_same_;
    std::unique_ptr<MapSurfaces>& surfaces = single ? brute_single_surfaces_ : brute_same_surfaces_;
    if (!maps) {
      MapSetParams bp = build_.maps;
      bp.index = "brute";
      if (single) bp.mode = MapMode::single;
      maps = make_maps(bp);
    }
    const auto key = std::make_tuple(single, ep.k, ep.max_dist, ep.disc, int(ep.area),
                                     ep.normal_cos, p.queries, p.reference.value_or("none"));
    auto it = refs_.find(key);
    if (it == refs_.end())
      it = refs_
               .emplace(
                   key,
                   estimates(IrradianceEstimator(*maps, ep, surfaces_for(*maps, surfaces, ep)), qs))
               .first;
    return it->second;
  }

  tbb::global_control threads_;
  Traced& t_;
  ScenePoint build_;  // the build parameters
  Partition partition_;
  MergedPartition merged_;  // merged mode
  uint64_t threshold_ = 0;  // merged mode: the maps' merge threshold
  std::unique_ptr<PhotonMapSet> maps_, brute_same_, brute_single_;
  std::unique_ptr<MapSurfaces> surfaces_, brute_same_surfaces_, brute_single_surfaces_;
  std::vector<double> partition_s_, balance_s_;
  std::map<std::tuple<bool, size_t, float, float, int, float, size_t, std::string>,
           std::vector<double>>
      refs_;
};

class SceneSweep : public SceneKind {
 public:
  SceneSweep() : SceneKind(scene_params(), scene_timings(), scene_figures()) {}

  void check(const ScenePoint& p) const override {
    check_common_params(p);
    if (p.queries < 1) throw ParamError("queries", " must be at least 1");
    if (p.precomputation.stride < 1) throw ParamError("stride", " must be at least 1");
    // The library's checks: ParamErrors naming the parameters as the table does.
    pmlab::validate(p.trace);
    pmlab::validate(static_cast<const PipelineParams&>(p));
    if (!(p.estimate.disc > 0)) throw ParamError("disc", " must be > 0");
    check_values(p);
    check_memory_once(p);
  }

  // The CLI's memory refusal, with the maps of this point's index, once per
  // photons, index and threads (under which the trace runs): at validation,
  // so that a point that cannot fit fails --dry-run, and a run before any
  // point. max_depth and batch are the tracer's defaults here, not keys: the
  // messages name photons, the key a user can change.
  void check_memory_once(const ScenePoint& p) const {
    const std::string photons = "photons = " + std::to_string(p.trace.photons);
    const std::string key = "memory\x1f" + std::to_string(p.trace.photons) + "\x1f" + p.maps.index +
                            "\x1f" + std::to_string(p.threads);
    checked_(key, [&] {
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(p.threads));
      check_photon_memory(p.trace, extra_bytes(p), photons, photons,
                          photons + " with the tracer's batches");
    });
  }

  // What the maps of this point's index add to each photon (an index built
  // on a sample: once per index).
  size_t extra_bytes(const ScenePoint& p) const {
    auto it = extra_bytes_.find(p.maps.index);
    if (it != extra_bytes_.end()) return it->second;
    PipelineParams pp;
    pp.maps.index = p.maps.index;
    return extra_bytes_[p.maps.index] = maps_bytes_per_photon(pp);
  }

  // The checks that cost, once per distinct value (CheckOnce): the scene (a
  // built-in made, a file opened), the index specs (an index made, not
  // built), the reference file opened (its rows are checked against the
  // scene when it is read).
  void check_values(const ScenePoint& p) const {
    checked_("scene\x1f" + p.scene, [&] { check_scene_param("scene", p.scene); });
    checked_("index\x1f" + p.maps.index,
             [&] { for_key("index", [&] { make_index(p.maps.index); }); });
    if (p.index_query)
      checked_("index_query\x1f" + p.maps.index + "\x1f" + *p.index_query, [&] {
        for_key("index_query", [&] {
          std::unique_ptr<PointIndex> index = make_index(p.maps.index);
          set_query_params(*index, *p.index_query);
        });
      });
    if (p.reference)
      checked_("reference\x1f" + *p.reference,
               [&] { check_readable_param("reference", *p.reference, "the reference file"); });
  }

  std::unique_ptr<SceneKind::Build> make_build(const ScenePoint& p) override {
    // Threads are part of the key, so that the trace time is that of the point's thread count.
    const auto key = std::make_tuple(p.scene, p.trace.photons, p.trace.seed, p.threads);
    if (!traced_ || key != traced_key_) {
      traced_.reset();
      const TraceParams tp = p.trace;
      // The memory was checked with the point (check_memory_once).
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(p.threads));
      auto t = std::make_unique<Traced>();
      t->scene = load_scene(p.scene);
      check_traceable(t->scene);
      t->embree = std::make_unique<EmbreeScene>(t->scene.mesh);
      Stopwatch watch;
      t->photons = trace_photons(t->scene.mesh, *t->embree, tp);
      t->trace_s = watch.seconds();
      traced_ = std::move(t);
      traced_key_ = key;
    }
    return std::make_unique<SceneSweepBuild>(p, *traced_);
  }

  // A model: 1 us per photon to trace, 100 ns per photon per tree level to
  // partition and balance, per query 1 us + 40 ns per neighbour per level.
  double estimate(const ScenePoint& p) const override {
    const double n = double(p.trace.photons), reps = double(p.repetitions);
    const double depth = std::log2(std::max(2.0, n));
    const double threads = double(std::max(1, p.threads));
    const double per_query = 1e-6 + 40e-9 * double(p.estimate.k) * depth;
    double s = 1e-6 * n / threads + reps * 100e-9 * n * depth;
    s += reps * double(p.queries) * per_query / threads;
    if (p.brute_check) s += double(p.queries) * n * 3e-9 * 2 / threads;
    if (p.precompute) s += reps * n / double(p.precomputation.stride) * per_query / threads;
    return s;
  }

 private:
  std::unique_ptr<Traced> traced_;
  std::tuple<std::string, size_t, uint64_t, int> traced_key_;
  CheckOnce checked_;
  mutable std::map<std::string, size_t> extra_bytes_;  // by index spec
};

}  // namespace

std::unique_ptr<SweepKind> make_scene_sweep() {
  return std::make_unique<SceneSweep>();
}

}  // namespace pmlab
