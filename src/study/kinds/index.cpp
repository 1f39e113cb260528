// Kind `index`: N random points split into M maps of N/M points, each
// uniform in its own unit cube (the paper's Figure 7), indexed by one back
// end; k-NN queries spread over the maps or all in one. Or a data set shaped
// like a photon map (study/dataset.h): data = photons, the first N stored
// photons of `scene` in one map, with query_data = surface, the estimate's
// surface queries; the approximate back ends' recall is scored against the
// data set's ground truth, cached on disk (study/ground_truth.h). Optionally each map
// keeps a photon payload in one of the record layouts (photon_records.h),
// read per neighbour after every query, and the points (with their payload)
// may be stored in the index's own order first. The parameters, timings and
// figures are declared below (index_params, kTimings, kFigures) and shown by
// `pmlab sweep --describe index`.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "base/error.h"
#include "base/memory_budget.h"
#include "base/points_csv.h"
#include "base/resident_memory.h"
#include "base/rng.h"
#include "base/stopwatch.h"
#include "indexes/build_indexes.h"
#include "indexes/photon_records.h"
#include "indexes/recall.h"
#include "indexes/registry.h"
#include "photon/photon.h"
#include "photon/pipeline.h"
#include "photon/surface_queries.h"
#include "study/dataset.h"
#include "study/ground_truth.h"
#include "study/point_maps.h"
#include "study/scene_param.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

// One grid point.
struct IndexPoint : SweepCommon {
  size_t points = 100000;
  size_t maps = 1;
  std::string index = "jensen";
  uint64_t seed = 1;
  std::string data = "random";
  std::optional<std::string> scene;
  std::string payload = "none";
  std::string locality = "input";
  std::optional<std::string> index_query;
  size_t queries = 1000;
  std::string query_data = "random";
  std::string spread = "all";
  size_t k = 50;
  std::optional<double> max_dist;
  std::string radius_cap = "max_dist";
};

const ParamTable<IndexPoint>& index_params() {
  using P = ParamTable<IndexPoint>;
  constexpr ParamRole build = ParamRole::build, query = ParamRole::query;
  static const P table = {
      P::repetitions(),
      P::param("points", &IndexPoint::points, build, "N, the points of all maps together"),
      P::param("maps", &IndexPoint::maps, build,
               "M: map m holds N/M points (the first N%M one more), uniform in its own unit "
               "cube"),
      P::param("index", &IndexPoint::index, build, "the back end, a registry spec"),
      P::threads(),
      P::param("seed", &IndexPoint::seed, build,
               "of the points (and their payload); with data = photons the tracer's seed"),
      P::param("data", &IndexPoint::data, build,
               "random: the maps' points uniform in their cubes; photons: the positions of the "
               "first N stored photons of `scene`, traced as pmlab trace traces them (its other "
               "parameters at their defaults), in one map (maps = 1)"),
      P::param("scene", &IndexPoint::scene, build,
               "the scene of data = photons and query_data = surface or photons: a built-in, a "
               ".toml or an .obj (points in its recentred mesh frame)"),
      P::param("payload", &IndexPoint::payload, build,
               "none, 40, 28 or 16: besides the index, each map keeps an array of that photon "
               "record (indexes/photon_records.h) holding each point's photon (its position, a "
               "pseudo-random power and direction fixed by seed, map and point); every timed "
               "query then reads each neighbour's record, sums its power and, for 40 and 28, "
               "tests its direction against a fixed normal, as an estimate does per photon; "
               "with none the query reads nothing more"),
      P::param("locality", &IndexPoint::locality, build,
               "input: the points and their payload in input order; tree: first reordered into "
               "the index's storage order (PointIndex::order(), unchanged when empty) by an "
               "untimed build, so that a query's neighbours are near in memory (balance times "
               "only the builds on the reordered points)"),
      P::param("index_query", &IndexPoint::index_query, query,
               "query parameters of the back end in spec form, e.g. flann-kdtree:checks=64"),
      P::param("queries", &IndexPoint::queries, query, "k-NN queries per repetition"),
      P::param("query_data", &IndexPoint::query_data, query,
               "random: uniform in the unit cube (stream 2); surface: points on `scene`'s surfaces "
               "as the scene sweep draws its queries (seed 7); photons: the first stored photons "
               "of another trace of `scene` (seed 2)"),
      P::param("spread", &IndexPoint::spread, query,
               "all: query i in map i % M, uniform in its cube; one: all in map 0"),
      P::param("k", &IndexPoint::k, query, "neighbours per query"),
      P::param("max_dist", &IndexPoint::max_dist, query, "search radius (none: unlimited)"),
      P::param("radius_cap", &IndexPoint::radius_cap, query,
               "max_dist: the search radius is max_dist; estimate: the irradiance estimate's "
               "default radius for the data (pmlab irradiance --max-dist: " +
                   std::to_string(int(100 * kDefaultMaxDistFraction)) +
                   " % of the bounding-box diagonal of `scene` for data = photons, of the unit "
                   "cube for random data), with max_dist unset"),
  };
  return table;
}

struct IndexTimings {
  std::vector<double> balance, query;
};

const TimingTable<IndexTimings>& index_timings() {
  static const TimingTable<IndexTimings> table = {
      {"balance", &IndexTimings::balance,
       "building all M indexes with build_indexes, wall clock, per repetition, after one "
       "untimed build that touches the memory first"},
      {"query", &IndexTimings::query,
       "mean seconds per k-NN query, each query timed alone, queries in parallel over "
       "`threads`; median/min/max over the repetitions of that mean"},
  };
  return table;
}

struct IndexFigures {
  std::optional<double> recall, nodes, distances, memory_bytes, resident_bytes, payload_bytes,
      radius, gathered_power, gathered_facing, serialized;
};

const FigureTable<IndexFigures>& index_figures() {
  static const FigureTable<IndexFigures> table = {
      {"recall", &IndexFigures::recall,
       "approximate back ends against brute (empty for exact ones)"},
      {"nodes", &IndexFigures::nodes, "per query (empty when the back end hides them)"},
      {"distances", &IndexFigures::distances, "per query (empty when the back end hides them)"},
      {"memory_bytes", &IndexFigures::memory_bytes,
       "the indexes' bytes per point, without the payload, as each back end counts them"},
      {"resident_bytes", &IndexFigures::resident_bytes,
       "the indexes' bytes per point measured the same way for every back end: the resident "
       "anonymous memory the untimed first build leaves (base/resident_memory.h; empty where "
       "/proc/self/smaps_rollup is absent)"},
      {"payload_bytes", &IndexFigures::payload_bytes,
       "the payload's bytes per point: the record size, 0 for none"},
      {"radius", &IndexFigures::radius,
       "the search radius the queries used (max_dist, or the estimate's default for "
       "radius_cap = estimate; empty for none)"},
      {"gathered_power", &IndexFigures::gathered_power,
       "the power summed per query over the neighbours' payload (empty for none; for exact "
       "back ends the same with either locality)"},
      {"gathered_facing", &IndexFigures::gathered_facing,
       "neighbours per query facing the normal (empty unless payload 40 or 28)"},
      {"serialized", &IndexFigures::serialized,
       "1 when the back end's searches run one at a time (ANN) on threads > 1, else 0"},
  };
  return table;
}

using IndexKind = SweepKindOf<IndexPoint, IndexTimings, IndexFigures>;

// A map's payload: the photon of each of its points, by the points' rows,
// in the one layout the `payload` parameter names (all empty for "none").
struct Payload {
  std::vector<Photon40> p40;
  std::vector<Photon28> p28;
  std::vector<Photon16> p16;
};

// Point `row` of map m's photon: power uniform in [0, 1)^3, direction
// uniform on the sphere; a function of (seed, m, row) only, so a point keeps
// its photon when the points are reordered.
PhotonData photon_of(uint64_t seed, size_t m, uint32_t row, const Vec3f& position) {
  Rng rng(map_seed(seed, m) ^ 0x5ca1ab1eull, row);
  const Rgb power(rng.uniform(), rng.uniform(), rng.uniform());
  const float z = 1 - 2 * rng.uniform(), phi = 6.28318530718f * rng.uniform();
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  return {position, power, {r * std::cos(phi), r * std::sin(phi), z}};
}

// The fixed surface normal of the direction test (normalize(1, 2, 3)).
const Vec3f kNormal(0.26726124f, 0.53452248f, 0.80178373f);

struct Gathered {
  double power = 0;     // sum of r + g + b over the neighbours
  uint64_t facing = 0;  // neighbours whose direction has dot(dir, kNormal) > 0
};

// What a photon-map estimate reads per neighbour: its payload record, power
// summed and, where the layout has one, the direction tested.
template <class Record>
void gather(const std::vector<Record>& payload, const std::vector<Neighbor>& found, Gathered& g) {
  double power = 0;
  uint64_t facing = 0;
  for (const Neighbor& nb : found) {
    const Record& r = payload[nb.id];
    const Rgb c = r.load_power();
    power += double(c.r) + double(c.g) + double(c.b);
    if constexpr (Record::kHasDirection) facing += dot(r.load_direction(), kNormal) > 0;
  }
  g.power += power, g.facing += facing;
}

// The last scene and photon positions a build point loaded, kept for the
// next: a sweep's build points (back ends, threads) share one data set, and
// loading Sponza and tracing 1e6 of its photons takes seconds each time.
struct LastDataSet {
  std::string scene_spec;
  std::shared_ptr<DataScene> scene;
  std::string photons_key;  // scene, count and seed of `photons`
  std::vector<Vec3f> photons;
};

LastDataSet& last_data_set() {
  static LastDataSet last;
  return last;
}

std::shared_ptr<DataScene> data_scene(const std::string& spec) {
  LastDataSet& last = last_data_set();
  if (!last.scene || last.scene_spec != spec) {
    last = {};  // one data set held at a time
    last.scene = load_data_scene(spec);
    last.scene_spec = spec;
  }
  return last.scene;
}

const std::vector<Vec3f>& data_photons(const std::string& spec, size_t n, uint64_t seed) {
  LastDataSet& last = last_data_set();
  const std::string key = spec + "\x1f" + std::to_string(n) + "\x1f" + std::to_string(seed);
  if (last.photons_key != key) {
    last.photons = photon_positions(*data_scene(spec), n, seed, sizeof(Vec3f),
                                    "points = " + std::to_string(n));
    last.photons_key = key;
  }
  return last.photons;
}

class IndexSweepBuild : public IndexKind::Build {
 public:
  explicit IndexSweepBuild(const IndexPoint& p)
      : threads_(tbb::global_control::max_allowed_parallelism, size_t(p.threads)) {
    const size_t n = p.points, maps = p.maps;
    const uint64_t seed = p.seed;
    payload_ = p.payload == "none" ? 0 : std::stoi(p.payload);
    if (p.data != "random" || p.query_data != "random") scene_ = data_scene(*p.scene);
    if (p.data == "photons")  // one map (check)
      points_.push_back(data_photons(*p.scene, n, seed));
    else
      for (size_t m = 0; m < maps; ++m)
        points_.push_back(random_points(map_points(n, maps, m), map_seed(seed, m)));
    // locality = tree: each map's points in its index's storage order, from
    // an untimed build; the timed builds below index the reordered points.
    std::vector<std::vector<uint32_t>> rows(maps);  // the input row of each point, when reordered
    if (p.locality == "tree") {
      for (size_t m = 0; m < maps; ++m) {
        std::unique_ptr<PointIndex> index = make_index(p.index);
        index->build(points_[m].data(), points_[m].size());
        rows[m] = index->order();
        index.reset();  // it may reference points_[m]
        if (rows[m].empty()) continue;
        std::vector<Vec3f> reordered(points_[m].size());
        for (size_t i = 0; i < reordered.size(); ++i) reordered[i] = points_[m][rows[m][i]];
        points_[m] = std::move(reordered);
      }
    }
    payloads_.resize(maps);
    for (size_t m = 0; m < maps; ++m) {
      auto fill = [&](auto& records) {
        records.resize(points_[m].size());
        for (size_t i = 0; i < records.size(); ++i) {
          const uint32_t row = rows[m].empty() ? uint32_t(i) : rows[m][i];
          records[i] = {};
          records[i].store(photon_of(seed, m, row, points_[m][i]));
        }
        payload_bytes_ += records.size() * sizeof(records[0]);
      };
      if (payload_ == 40) fill(payloads_[m].p40);
      if (payload_ == 28) fill(payloads_[m].p28);
      if (payload_ == 16) fill(payloads_[m].p16);
    }
    // Repetition -1 is an untimed warm-up: the first build of a size touches
    // its memory for the first time (page faults: 3x the build for small maps
    // on the machine of experiments/RESULTS.md), not the cost of balancing.
    for (long long r = -1; r < p.repetitions; ++r) {
      indexes_.clear();  // one set alive at a time
      for (size_t m = 0; m < maps; ++m) indexes_.push_back(make_index(p.index));
      std::vector<IndexBuild> list;
      for (size_t m = 0; m < maps; ++m)
        list.push_back({indexes_[m].get(), points_[m].data(), points_[m].size()});
      Stopwatch watch;
      if (r < 0)  // the untimed build also measures what the indexes hold
        resident_ = resident_growth([&] { build_indexes(list); });
      else
        build_indexes(list);
      if (r >= 0) balance_.push_back(watch.seconds());
    }
    for (const auto& index : indexes_) memory_ += index->memory_bytes();
    total_points_ = n;
  }

  IndexKind::Result run(const IndexPoint& p) override {
    const size_t maps = indexes_.size();
    const size_t q_count = p.queries;
    const size_t k = p.k;
    const std::optional<double> radius = radius_of(p);
    const float r2max = radius ? float(*radius * *radius) : std::numeric_limits<float>::infinity();
    const bool all = p.spread == "all";
    // Every point sets its query parameters, to their defaults without
    // index_query: an earlier point's must not carry over.
    for (auto& index : indexes_) set_query_params(*index, p.index_query.value_or(index->name()));
    const std::vector<Vec3f>& queries = queries_of(p);
    auto map_of = [&](size_t q) { return all ? q % maps : 0; };

    PointIndex& first = *indexes_.front();
    const bool exact = first.exact();
    std::vector<std::vector<Neighbor>> answers(exact ? 0 : q_count);
    IndexKind::Result m;
    m.timings.balance = balance_;
    QueryStats stats;
    Gathered gathered;  // of the first repetition: every one reads the same
    for (long long r = 0; r < p.repetitions; ++r) {
      struct Scratch {
        std::vector<Neighbor> out;
        QueryStats stats;
        Gathered gathered;
        double seconds = 0;
      };
      tbb::enumerable_thread_specific<Scratch> scratch;
      tbb::parallel_for(tbb::blocked_range<size_t>(0, q_count), [&](const auto& range) {
        Scratch& s = scratch.local();
        for (size_t q = range.begin(); q != range.end(); ++q) {
          const size_t mi = map_of(q);
          const size_t kk = std::min(k, points_[mi].size());
          Stopwatch watch;
          indexes_[mi]->knn(queries[q], kk, r2max, s.out, s.stats);
          if (payload_ == 40) gather(payloads_[mi].p40, s.out, s.gathered);
          if (payload_ == 28) gather(payloads_[mi].p28, s.out, s.gathered);
          if (payload_ == 16) gather(payloads_[mi].p16, s.out, s.gathered);
          s.seconds += watch.seconds();
          if (!exact && r == 0) answers[q] = s.out;
        }
      });
      double seconds = 0;
      for (const Scratch& s : scratch) {
        seconds += s.seconds;
        if (r == 0) {
          stats += s.stats;
          gathered.power += s.gathered.power;
          gathered.facing += s.gathered.facing;
        }
      }
      m.timings.query.push_back(seconds / double(q_count));
    }
    IndexFigures& f = m.figures;
    if (!exact) f.recall = recall_against_truth(answers, queries, map_of, k, r2max);
    if (first.counts_nodes()) f.nodes = double(stats.nodes_visited) / double(q_count);
    if (first.counts_distances()) f.distances = double(stats.distances) / double(q_count);
    f.memory_bytes = double(memory_) / double(total_points_);
    if (resident_) f.resident_bytes = double(*resident_) / double(total_points_);
    f.radius = radius;
    f.payload_bytes = double(payload_bytes_) / double(total_points_);
    if (payload_ != 0) f.gathered_power = gathered.power / double(q_count);
    if (payload_ == 40 || payload_ == 28)
      f.gathered_facing = double(gathered.facing) / double(q_count);
    f.serialized = !first.concurrent() && p.threads > 1 ? 1 : 0;
    return m;
  }

 private:
  // The search radius: max_dist, or for radius_cap = estimate the estimate's
  // default over the points' extent (resolve_max_dist).
  std::optional<double> radius_of(const IndexPoint& p) const {
    if (p.radius_cap != "estimate") return p.max_dist;
    if (p.data == "photons") return double(resolve_max_dist({}, scene_->scene.mesh));
    return kDefaultMaxDistFraction * std::sqrt(3.0);  // the unit cube's diagonal
  }

  // The query points of `query_data`, kept while the next point asks for the same.
  const std::vector<Vec3f>& queries_of(const IndexPoint& p) {
    const std::string key = p.query_data + "\x1f" + std::to_string(p.queries);
    if (key == queries_key_) return queries_;
    if (p.query_data == "surface")
      queries_ = surface_points(*scene_, p.queries, kSurfaceQuerySeed);
    else if (p.query_data == "photons")
      queries_ = photon_positions(*scene_, p.queries, kQuerySeed, sizeof(Vec3f),
                                  "queries = " + std::to_string(p.queries));
    else
      queries_ = random_points(p.queries, kQuerySeed);
    queries_key_ = key;
    return queries_;
  }

  // Recall against the data set's ground truth (from the disk cache, or
  // computed by brute force and stored): the same figure as brute's answers
  // give, since recall reads only the true k-th distance and count.
  template <class MapOf>
  double recall_against_truth(const std::vector<std::vector<Neighbor>>& answers,
                              const std::vector<Vec3f>& queries, MapOf map_of, size_t k,
                              float r2max) {
    TruthRequest request;
    for (const auto& pts : points_) request.maps.push_back({pts.data(), pts.size()});
    request.queries = &queries;
    if (points_.size() > 1)
      for (size_t q = 0; q < queries.size(); ++q) request.map_of.push_back(uint32_t(map_of(q)));
    request.k = k;
    request.r2max = r2max;
    return mean_recall(answers, ground_truth(request, default_ground_truth_cache_dir()).answers);
  }

  tbb::global_control threads_;
  std::vector<std::vector<Vec3f>> points_;
  std::shared_ptr<DataScene> scene_;  // for photons and surface data
  std::optional<size_t> resident_;    // bytes the untimed build left resident
  std::vector<std::unique_ptr<PointIndex>> indexes_;
  std::vector<Vec3f> queries_;
  std::string queries_key_;
  std::vector<Payload> payloads_;  // by map, rows as points_
  int payload_ = 0;                // the record's bytes: 40, 28 or 16; 0 for none
  std::vector<double> balance_;
  size_t memory_ = 0, payload_bytes_ = 0, total_points_ = 0;
};

// Refuses (InputError naming the point's `points`) a point that cannot fit:
// per point its position, payload record and index (and with locality tree
// its row and the reordered copy); per query its point and, for an
// approximate back end, its answer. index_bytes: index_bytes_per_point of
// its back end.
void check_index_point_memory(const IndexPoint& p, double index_bytes) {
  const size_t payload = p.payload == "none" ? 0 : size_t(std::stoi(p.payload));
  const size_t index = size_t(std::ceil(index_bytes));
  // data = photons: the tracer's records until their positions are copied out.
  const size_t per_point = sizeof(Vec3f) + payload + index +
                           (p.locality == "tree" ? sizeof(Vec3f) + 4 : 0) +
                           (p.data == "photons" ? sizeof(Photon) : 0);
  const size_t per_query =
      saturating_add(sizeof(Vec3f) + sizeof(std::vector<Neighbor>),
                     make_index(p.index)->exact() ? 0 : saturating_bytes(p.k, sizeof(Neighbor)));
  check_memory(
      saturating_add(saturating_bytes(p.points, per_point), saturating_bytes(p.queries, per_query)),
      "points = " + std::to_string(p.points),
      std::to_string(per_point) + " B per point with its index and payload" +
          (p.data == "photons" ? " and its traced photon" : "") + ", " + std::to_string(p.queries) +
          " queries at " + std::to_string(per_query) + " B");
}

class IndexSweep : public IndexKind {
 public:
  IndexSweep() : IndexKind(index_params(), index_timings(), index_figures()) {}

  void check(const IndexPoint& p) const override {
    auto positive = [](const std::string& name, size_t v) {
      if (v < 1) throw ParamError(name, " must be at least 1");
    };
    check_common_params(p);
    positive("points", p.points);
    positive("maps", p.maps);
    positive("queries", p.queries);
    positive("k", p.k);
    if (p.points > kMaxPoints) throw ParamError("points", " must be at most 1e9");
    if (p.maps > p.points)
      throw ParamError("maps", " must not exceed points (" + std::to_string(p.points) + ")");
    if (p.spread != "all" && p.spread != "one") throw ParamError("spread", " must be all or one");
    if (p.payload != "none" && p.payload != "40" && p.payload != "28" && p.payload != "16")
      throw ParamError("payload", " must be none, 40, 28 or 16");
    if (p.locality != "input" && p.locality != "tree")
      throw ParamError("locality", " must be input or tree");
    if (p.max_dist && !(*p.max_dist >= 0))
      throw ParamError("max_dist", " must be >= 0 or \"none\"");
    if (p.radius_cap != "max_dist" && p.radius_cap != "estimate")
      throw ParamError("radius_cap", " must be max_dist or estimate");
    if (p.radius_cap == "estimate" && p.max_dist)
      throw ParamError("radius_cap",
                       " = estimate takes the estimate's radius: leave max_dist unset");
    check_data(p);
    check_specs(p);
    // At validation, so that a point that cannot fit fails --dry-run, and a
    // run before any point; once per distinct value of what drives it.
    checked_("memory\x1f" + p.index + "\x1f" + p.payload + "\x1f" + p.locality + "\x1f" + p.data +
                 "\x1f" + std::to_string(p.points) + "\x1f" + std::to_string(p.queries) + "\x1f" +
                 std::to_string(p.k),
             [&] { check_index_point_memory(p, index_bytes(p.index)); });
  }

  // The data set: its kinds, one map for photons, a scene for what needs one.
  void check_data(const IndexPoint& p) const {
    if (p.data != "random" && p.data != "photons")
      throw ParamError("data", " must be random or photons");
    if (p.query_data != "random" && p.query_data != "surface" && p.query_data != "photons")
      throw ParamError("query_data", " must be random, surface or photons");
    // The photons are one set: splitting them by the scene's partition is the
    // scene kind's study (maps = topology).
    if (p.data == "photons" && p.maps != 1)
      throw ParamError("maps", " must be 1 with data = photons (the photons are one map)");
    const char* needs = p.data == "photons"        ? "data = photons"
                        : p.query_data != "random" ? "query_data"
                                                   : nullptr;
    if (needs && !p.scene)
      throw ParamError("scene", std::string(" is needed by ") + needs +
                                    (needs[0] == 'q' ? " = " + p.query_data : "") +
                                    " (a built-in, a .toml or an .obj)");
    if (needs) checked_("scene\x1f" + *p.scene, [&] { check_scene_param("scene", *p.scene); });
  }

  // index_bytes_per_point (an index built on a sample): once per spec.
  double index_bytes(const std::string& spec) const {
    auto it = index_bytes_.find(spec);
    if (it != index_bytes_.end()) return it->second;
    return index_bytes_[spec] = index_bytes_per_point(spec);
  }

  // The back end's spec and its query spec, parsed (an index made, not
  // built) once per distinct pair.
  void check_specs(const IndexPoint& p) const {
    checked_("index\x1f" + p.index, [&] {
      for_key("index", [&] { make_index(p.index); });  // listing the back ends
    });
    if (p.index_query)
      checked_("index_query\x1f" + p.index + "\x1f" + *p.index_query, [&] {
        for_key("index_query", [&] {
          std::unique_ptr<PointIndex> index = make_index(p.index);
          set_query_params(*index, *p.index_query);
        });
      });
  }

  std::unique_ptr<IndexKind::Build> make_build(const IndexPoint& p) override {
    return std::make_unique<IndexSweepBuild>(p);
  }

  // A model, not a measurement: 80 ns per point per level of the trees'
  // depth to build, 2 us + 30 ns per neighbour per level to query.
  double estimate(const IndexPoint& p) const override {
    const double n = double(p.points), maps = double(p.maps);
    const double depth = std::log2(std::max(2.0, n / maps));
    const double reps = double(p.repetitions);
    const double threads = double(std::max(1, p.threads));
    const double build = 80e-9 * n * depth * (p.locality == "tree" ? 2 : 1);
    const double query = double(p.queries) * (2e-6 + 30e-9 * double(p.k) * depth) / threads;
    return reps * (build + query);
  }

 private:
  CheckOnce checked_;
  mutable std::map<std::string, double> index_bytes_;  // by index spec
};

}  // namespace

std::unique_ptr<SweepKind> make_index_sweep() {
  return std::make_unique<IndexSweep>();
}

}  // namespace pmlab
