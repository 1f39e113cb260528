// Kind `scene`: the photon pipeline on a scene (trace, partition, maps,
// estimate or precomputed lookup) at surface query points, with the error
// against brute-force references over the same photons and, given a
// `reference` file (pmlab reference), against path-traced irradiance
// (sweep_config.h).
//
// Query points: those of the reference file, or `queries` points uniform by
// area over the triangles of the non-emitting, non-degenerate polygons,
// drawn from the fixed stream Rng(kQuerySeed, 0), each with its polygon's
// front normal.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <tuple>

#include "accuracy/error_metrics.h"
#include "accuracy/reference_file.h"
#include "base/error.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "base/stopwatch.h"
#include "indexes/registry.h"
#include "photon/irradiance.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "photon/photon_tracer.h"
#include "photon/pipeline.h"
#include "photon/precompute.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "scene/surface_area.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

constexpr uint64_t kQuerySeed = 7;

enum Timing { kTrace, kPartition, kBalance, kPrecompute, kEstimate };
enum Figure { kRelRmse, kRelRmseSingle, kMeanE, kMaps, kLargestMap, kBytesPerPhoton };
// Against the reference file: over all points, then per region.
const std::vector<std::string> kErrorFigures = {"err_rmse",        "err_rel_rmse", "err_bias",
                                                "err_rel_bias",    "err_p95",      "err_bad",
                                                "err_ref_limited", "err_ref_se"};
const std::vector<std::string> kRegions = {"interior", "crease", "boundary"};

using B = ParamRole;
using T = ParamType;

std::string at(const Params& p) {
  return " (point " + p.describe() + ")";
}

std::vector<SurfaceQuery> sample_surface(const Mesh& mesh, size_t n) {
  const SurfaceArea area = surface_area(mesh);
  Rng rng(kQuerySeed, 0);
  std::vector<SurfaceQuery> out;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t t = area.triangle_at(double(rng.uniform()) * area.total());
    const auto& tr = mesh.triangles[t];
    const uint32_t poly = mesh.triangle_polygon[t];
    const Vec3f p = uniform_on_triangle(mesh.positions[tr[0]], mesh.positions[tr[1]],
                                        mesh.positions[tr[2]], rng);
    out.push_back({p, Vec3f(mesh.normals[poly]), poly});
  }
  return out;
}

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

EstimateParams estimate_params(const Params& p, const Mesh& mesh) {
  EstimateParams e;
  e.k = size_t(p.integer("k"));
  e.max_dist = p.none("max_dist") ? 0 : float(p.number("max_dist"));
  e.max_dist = resolve_max_dist(e, mesh);
  e.disc = float(p.number("disc"));
  e.area = parse_area_method(p.str("area"));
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

// The figures of kErrorFigures, then rel_rmse and rel_bias per region.
std::vector<std::optional<double>> error_figures(const std::vector<Rgb>& e,
                                                 const ReferenceSet& ref) {
  std::vector<ErrorPoint> points(e.size());
  for (size_t i = 0; i < e.size(); ++i) points[i] = {e[i], ref.value[i], ref.se[i], ref.region[i]};
  const auto by_region = error_metrics_by_region(points);
  auto finite = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
  const ErrorMetrics& all = by_region.front().second;
  std::vector<std::optional<double>> f = {finite(all.rmse),
                                          finite(all.rel_rmse),
                                          finite(all.bias),
                                          finite(all.rel_bias),
                                          finite(all.p95_rel),
                                          double(all.nan + all.inf + all.negative),
                                          all.rmse_reference_limited ? 1.0 : 0.0,
                                          finite(all.reference_se_rms / all.reference_mean)};
  for (bool bias : {false, true})
    for (const std::string& region : kRegions) {
      std::optional<double> v;
      for (const auto& [name, m] : by_region)
        if (name == region) v = finite(bias ? m.rel_bias : m.rel_rmse);
      f.push_back(v);
    }
  return f;
}

std::optional<double> rel_rmse(const std::vector<double>& e, const std::vector<double>& ref) {
  double se = 0, mean = 0;
  for (size_t i = 0; i < e.size(); ++i) se += (e[i] - ref[i]) * (e[i] - ref[i]), mean += ref[i];
  mean /= double(e.size());
  if (!(mean > 0)) return std::nullopt;
  return std::sqrt(se / double(e.size())) / mean;
}

class SceneSweepBuild : public SweepBuild {
 public:
  SceneSweepBuild(const Params& p, Traced& traced)
      : threads_(tbb::global_control::max_allowed_parallelism, size_t(p.integer("threads"))),
        t_(traced) {
    const Mesh& mesh = t_.scene.mesh;
    PartitionParams pp;
    pp.alpha_deg = p.number("alpha");
    pp.seams = p.boolean("seams");
    params_.mode = parse_map_mode(p.str("maps"));
    params_.index = p.str("index");
    params_.min_photons = size_t(p.integer("min_photons"));
    for (long long r = 0; r < p.integer("repetitions"); ++r) {
      Stopwatch partition;
      partition_ = partition_stage(mesh, pp);
      partition_s_.push_back(partition.seconds());
      maps_.reset();
      Stopwatch balance;
      maps_ = std::make_unique<PhotonMapSet>(t_.photons.photons, partition_.map_of_polygon,
                                             partition_.maps, params_);
      balance_s_.push_back(balance.seconds());
    }
  }

  Measurement run(const Params& p) override {
    const Mesh& mesh = t_.scene.mesh;
    if (p.str("index_query") != "none")
      for (size_t m = 0; m < maps_->maps(); ++m)
        set_query_params(*maps_->map(m).index, p.str("index_query"));
    const ReferenceSet* ref =
        p.str("reference") == "none" ? nullptr : &t_.reference(p.str("reference"));
    const std::vector<SurfaceQuery> qs =
        ref ? ref->queries : sample_surface(mesh, size_t(p.integer("queries")));
    const EstimateParams ep = estimate_params(p, mesh);
    const IrradianceEstimator est(*maps_, ep);
    const long long reps = p.integer("repetitions");
    Measurement m;
    m.timings.resize(5);
    m.timings[kTrace] = {t_.trace_s};
    m.timings[kPartition] = partition_s_;
    m.timings[kBalance] = balance_s_;

    std::unique_ptr<PrecomputedIrradiance> pre;
    if (p.boolean("precompute")) {
      PrecomputeParams pc;
      pc.stride = size_t(p.integer("stride"));
      pc.normal_cos = float(p.number("normal_cos"));
      for (long long r = 0; r < reps; ++r) {
        pre.reset();
        Stopwatch watch;
        pre = std::make_unique<PrecomputedIrradiance>(est, mesh, pc);
        m.timings[kPrecompute].push_back(watch.seconds());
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
      m.timings[kEstimate].push_back(seconds / double(qs.size()));
    }

    m.figures.resize(6);
    std::vector<double> green(e.size());
    for (size_t i = 0; i < e.size(); ++i) green[i] = e[i].g;
    if (p.boolean("brute_check")) {
      m.figures[kRelRmse] = rel_rmse(green, reference(p, qs, ep, false));
      m.figures[kRelRmseSingle] = rel_rmse(green, reference(p, qs, ep, true));
    }
    double mean = 0;
    for (double v : green) mean += v;
    m.figures[kMeanE] = mean / double(e.size());
    size_t largest = 0;
    for (size_t i = 0; i < maps_->maps(); ++i) largest = std::max(largest, maps_->map(i).size());
    m.figures[kMaps] = double(maps_->maps());
    m.figures[kLargestMap] = double(largest);
    if (maps_->photons())
      m.figures[kBytesPerPhoton] =
          double(maps_->index_bytes() + maps_->payload_bytes()) / double(maps_->photons());
    if (ref) {
      const auto f = error_figures(e, *ref);
      m.figures.insert(m.figures.end(), f.begin(), f.end());
    } else {
      m.figures.resize(m.figures.size() + kErrorFigures.size() + 2 * kRegions.size());
    }
    return m;
  }

 private:
  // Brute force over the same photons, in this build's maps mode or in
  // single mode: built once, its estimates cached per estimate setting.
  const std::vector<double>& reference(const Params& p, const std::vector<SurfaceQuery>& qs,
                                       const EstimateParams& ep, bool single) {
    std::unique_ptr<PhotonMapSet>& maps = single ? brute_single_ : brute_same_;
    if (!maps) {
      MapSetParams bp = params_;
      bp.index = "brute";
      if (single) bp.mode = MapMode::single;
      maps = std::make_unique<PhotonMapSet>(t_.photons.photons, partition_.map_of_polygon,
                                            partition_.maps, bp);
    }
    const auto key = std::make_tuple(single, ep.k, ep.max_dist, ep.disc, int(ep.area),
                                     size_t(p.integer("queries")), p.str("reference"));
    auto it = refs_.find(key);
    if (it == refs_.end())
      it = refs_.emplace(key, estimates(IrradianceEstimator(*maps, ep), qs)).first;
    return it->second;
  }

  tbb::global_control threads_;
  Traced& t_;
  MapSetParams params_;
  Partition partition_;
  std::unique_ptr<PhotonMapSet> maps_, brute_same_, brute_single_;
  std::vector<double> partition_s_, balance_s_;
  std::map<std::tuple<bool, size_t, float, float, int, size_t, std::string>, std::vector<double>>
      refs_;
};

class SceneSweep : public SweepKind {
 public:
  const std::vector<ParamDef>& params() const override { return scene_sweep_params(); }
  const std::vector<std::string>& timings() const override {
    static const std::vector<std::string> t = {"trace", "partition", "balance", "precompute",
                                               "estimate"};
    return t;
  }
  const std::vector<std::string>& figures() const override {
    static const std::vector<std::string> f = [] {
      std::vector<std::string> f = {"rel_rmse",  "rel_rmse_single", "mean_e",
                                    "map_count", "largest_map",     "bytes_per_photon"};
      f.insert(f.end(), kErrorFigures.begin(), kErrorFigures.end());
      for (const char* what : {"err_rel_rmse_", "err_rel_bias_"})
        for (const std::string& region : kRegions) f.push_back(what + region);
      return f;
    }();
    return f;
  }

  void validate(const Params& p) const override {
    for (const char* name : {"repetitions", "photons", "threads", "k", "queries", "stride"})
      if (p.integer(name) < 1)
        throw UsageError(std::string(name) + " must be at least 1, got " + p.get(name).text +
                         at(p));
    if (p.integer("seed") < 0 || p.integer("min_photons") < 0)
      throw UsageError("seed and min_photons must be >= 0" + at(p));
    try {
      parse_map_mode(p.str("maps"));
      parse_area_method(p.str("area"));
      PartitionParams pp;
      pp.alpha_deg = p.number("alpha");
      check_partition_params(pp);
      make_index(p.str("index"));
      if (p.str("index_query") != "none") {
        std::unique_ptr<PointIndex> index = make_index(p.str("index"));
        set_query_params(*index, p.str("index_query"));
      }
    } catch (const UsageError& e) {
      throw UsageError(std::string(e.what()) + at(p));
    }
    if (!p.none("max_dist") && !(p.number("max_dist") > 0))
      throw UsageError("max_dist must be > 0 or \"none\"" + at(p));
    if (!(p.number("disc") > 0)) throw UsageError("disc must be > 0" + at(p));
    // Before any work; the file's rows are checked against the scene when read.
    if (p.str("reference") != "none" && !std::ifstream(p.str("reference")))
      throw InputError(p.str("reference") + ": cannot read the reference file" + at(p));
  }

  std::unique_ptr<SweepBuild> build(const Params& p) override {
    // Threads are part of the key, so that the trace time is that of the point's thread count.
    const auto key = std::make_tuple(p.str("scene"), p.integer("photons"), p.integer("seed"),
                                     p.integer("threads"));
    if (!traced_ || key != traced_key_) {
      traced_.reset();
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                  size_t(p.integer("threads")));
      auto t = std::make_unique<Traced>();
      t->scene = load_scene(p.str("scene"));
      check_traceable(t->scene);
      t->embree = std::make_unique<EmbreeScene>(t->scene.mesh);
      TraceParams tp;
      tp.photons = size_t(p.integer("photons"));
      tp.seed = uint64_t(p.integer("seed"));
      // The CLI's memory refusal, with the maps of this point's index.
      PipelineParams pp;
      pp.maps.index = p.str("index");
      const size_t extra = maps_bytes_per_photon(pp);
      Stopwatch watch;
      t->photons = trace_checked(t->scene, *t->embree, tp, extra,
                                 "photons = " + std::to_string(tp.photons) + at(p));
      t->trace_s = watch.seconds();
      traced_ = std::move(t);
      traced_key_ = key;
    }
    return std::make_unique<SceneSweepBuild>(p, *traced_);
  }

  // A model: 1 us per photon to trace, 100 ns per photon per tree level to
  // partition and balance, per query 1 us + 40 ns per neighbour per level.
  double estimate_seconds(const Params& p) const override {
    const double n = double(p.integer("photons")), reps = double(p.integer("repetitions"));
    const double depth = std::log2(std::max(2.0, n));
    const double threads = double(std::max(1LL, p.integer("threads")));
    const double per_query = 1e-6 + 40e-9 * double(p.integer("k")) * depth;
    double s = 1e-6 * n / threads + reps * 100e-9 * n * depth;
    s += reps * double(p.integer("queries")) * per_query / threads;
    if (p.boolean("brute_check")) s += double(p.integer("queries")) * n * 3e-9 * 2 / threads;
    if (p.boolean("precompute")) s += reps * n / double(p.integer("stride")) * per_query / threads;
    return s;
  }

 private:
  std::unique_ptr<Traced> traced_;
  std::tuple<std::string, long long, long long, long long> traced_key_;
};

}  // namespace

const std::vector<ParamDef>& scene_sweep_params() {
  static const std::vector<ParamDef> defs = {
      {"repetitions", T::integer, B::build, "3"},    {"scene", T::text, B::build, "cornell"},
      {"photons", T::integer, B::build, "20000"},    {"seed", T::integer, B::build, "1"},
      {"maps", T::text, B::build, "topology"},       {"alpha", T::number, B::build, "30"},
      {"seams", T::boolean, B::build, "false"},      {"min_photons", T::integer, B::build, "1000"},
      {"index", T::text, B::build, "jensen"},        {"threads", T::integer, B::build, "0"},
      {"index_query", T::text, B::query, "none"},    {"k", T::integer, B::query, "200"},
      {"max_dist", T::number, B::query, "none"},     {"area", T::text, B::query, "disc"},
      {"disc", T::number, B::query, "0.1"},          {"precompute", T::boolean, B::query, "false"},
      {"stride", T::integer, B::query, "4"},         {"normal_cos", T::number, B::query, "0.9"},
      {"queries", T::integer, B::query, "1000"},     {"reference", T::text, B::query, "none"},
      {"brute_check", T::boolean, B::query, "true"},
  };
  return defs;
}

std::unique_ptr<SweepKind> make_scene_sweep() {
  return std::make_unique<SceneSweep>();
}

}  // namespace pmlab
