// Kind `index`: N random points split into M maps of N/M points, each
// uniform in its own unit cube (the paper's Figure 7), indexed by one back
// end; k-NN queries spread over the maps or all in one. Optionally each map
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
#include "base/rng.h"
#include "base/stopwatch.h"
#include "indexes/build_indexes.h"
#include "indexes/photon_records.h"
#include "indexes/recall.h"
#include "indexes/registry.h"
#include "photon/pipeline.h"
#include "study/point_maps.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

// One grid point.
struct IndexPoint : SweepCommon {
  size_t points = 100000;
  size_t maps = 1;
  std::string index = "jensen";
  uint64_t seed = 1;
  std::string payload = "none";
  std::string locality = "input";
  std::optional<std::string> index_query;
  size_t queries = 1000;
  std::string spread = "all";
  size_t k = 50;
  std::optional<double> max_dist;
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
      P::param("seed", &IndexPoint::seed, build, "of the points (and their payload)"),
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
      P::param("spread", &IndexPoint::spread, query,
               "all: query i in map i % M, uniform in its cube; one: all in map 0"),
      P::param("k", &IndexPoint::k, query, "neighbours per query"),
      P::param("max_dist", &IndexPoint::max_dist, query, "search radius (none: unlimited)"),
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
  std::optional<double> recall, nodes, distances, memory_bytes, payload_bytes, gathered_power,
      gathered_facing, serialized;
};

const FigureTable<IndexFigures>& index_figures() {
  static const FigureTable<IndexFigures> table = {
      {"recall", &IndexFigures::recall,
       "approximate back ends against brute (empty for exact ones)"},
      {"nodes", &IndexFigures::nodes, "per query (empty when the back end hides them)"},
      {"distances", &IndexFigures::distances, "per query (empty when the back end hides them)"},
      {"memory_bytes", &IndexFigures::memory_bytes,
       "the indexes' bytes per point, without the payload"},
      {"payload_bytes", &IndexFigures::payload_bytes,
       "the payload's bytes per point: the record size, 0 for none"},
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

class IndexSweepBuild : public IndexKind::Build {
 public:
  explicit IndexSweepBuild(const IndexPoint& p)
      : threads_(tbb::global_control::max_allowed_parallelism, size_t(p.threads)) {
    const size_t n = p.points, maps = p.maps;
    const uint64_t seed = p.seed;
    payload_ = p.payload == "none" ? 0 : std::stoi(p.payload);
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
    const float r2max =
        p.max_dist ? float(*p.max_dist * *p.max_dist) : std::numeric_limits<float>::infinity();
    const bool all = p.spread == "all";
    if (p.index_query)
      for (auto& index : indexes_) set_query_params(*index, *p.index_query);
    const std::vector<Vec3f> queries = random_points(q_count, kQuerySeed);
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
    if (!exact) f.recall = recall_against_brute(answers, queries, map_of, k, r2max);
    if (first.counts_nodes()) f.nodes = double(stats.nodes_visited) / double(q_count);
    if (first.counts_distances()) f.distances = double(stats.distances) / double(q_count);
    f.memory_bytes = double(memory_) / double(total_points_);
    f.payload_bytes = double(payload_bytes_) / double(total_points_);
    if (payload_ != 0) f.gathered_power = gathered.power / double(q_count);
    if (payload_ == 40 || payload_ == 28)
      f.gathered_facing = double(gathered.facing) / double(q_count);
    f.serialized = !first.concurrent() && p.threads > 1 ? 1 : 0;
    return m;
  }

 private:
  template <class MapOf>
  double recall_against_brute(const std::vector<std::vector<Neighbor>>& answers,
                              const std::vector<Vec3f>& queries, MapOf map_of, size_t k,
                              float r2max) {
    if (brute_.empty()) {
      for (const auto& pts : points_) {
        brute_.push_back(make_index("brute"));
        brute_.back()->build(pts.data(), pts.size());
      }
    }
    tbb::enumerable_thread_specific<std::vector<Neighbor>> scratch;
    std::vector<double> scores(queries.size());
    tbb::parallel_for(size_t(0), queries.size(), [&](size_t q) {
      QueryStats ignored;
      const size_t mi = map_of(q);
      brute_[mi]->knn(queries[q], std::min(k, points_[mi].size()), r2max, scratch.local(), ignored);
      scores[q] = recall(answers[q], scratch.local());
    });
    double sum = 0;
    for (double s : scores) sum += s;
    return sum / double(queries.size());
  }

  tbb::global_control threads_;
  std::vector<std::vector<Vec3f>> points_;
  std::vector<std::unique_ptr<PointIndex>> indexes_, brute_;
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
  const size_t per_point =
      sizeof(Vec3f) + payload + index + (p.locality == "tree" ? sizeof(Vec3f) + 4 : 0);
  const size_t per_query =
      saturating_add(sizeof(Vec3f) + sizeof(std::vector<Neighbor>),
                     make_index(p.index)->exact() ? 0 : saturating_bytes(p.k, sizeof(Neighbor)));
  check_memory(
      saturating_add(saturating_bytes(p.points, per_point), saturating_bytes(p.queries, per_query)),
      "points = " + std::to_string(p.points),
      std::to_string(per_point) + " B per point with its index and payload, " +
          std::to_string(p.queries) + " queries at " + std::to_string(per_query) + " B");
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
    check_specs(p);
    // At validation, so that a point that cannot fit fails --dry-run, and a
    // run before any point; once per distinct value of what drives it.
    checked_("memory\x1f" + p.index + "\x1f" + p.payload + "\x1f" + p.locality + "\x1f" +
                 std::to_string(p.points) + "\x1f" + std::to_string(p.queries) + "\x1f" +
                 std::to_string(p.k),
             [&] { check_index_point_memory(p, index_bytes(p.index)); });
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
