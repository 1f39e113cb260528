// Kind `index`: N random points split into M maps of N/M points, each
// uniform in its own unit cube (the paper's Figure 7), indexed by one back
// end; k-NN queries spread over the maps or all in one (sweep_config.h).
// Optionally each map keeps a photon payload in one of the record layouts
// (photon_records.h), read per neighbour after every query, and the points
// (with their payload) may be stored in the index's own order first.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/error.h"
#include "base/points_csv.h"
#include "base/rng.h"
#include "base/stopwatch.h"
#include "indexes/build_indexes.h"
#include "indexes/photon_records.h"
#include "indexes/recall.h"
#include "indexes/registry.h"
#include "study/point_maps.h"
#include "study/sweep.h"

namespace pmlab {

namespace {

enum Timing { kBalance, kQuery };
enum Figure { kRecall, kNodes, kDistances, kMemory, kPayloadBytes, kPower, kFacing };

using B = ParamRole;
using T = ParamType;

std::string at(const Params& p) {
  return " (point " + p.describe() + ")";
}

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

class IndexSweepBuild : public SweepBuild {
 public:
  explicit IndexSweepBuild(const Params& p)
      : threads_(tbb::global_control::max_allowed_parallelism, size_t(p.integer("threads"))) {
    const size_t n = size_t(p.integer("points")), maps = size_t(p.integer("maps"));
    const uint64_t seed = uint64_t(p.integer("seed"));
    payload_ = p.str("payload") == "none" ? 0 : std::stoi(p.str("payload"));
    for (size_t m = 0; m < maps; ++m)
      points_.push_back(random_points(map_points(n, maps, m), map_seed(seed, m)));
    // locality = tree: each map's points in its index's storage order, from
    // an untimed build; the timed builds below index the reordered points.
    std::vector<std::vector<uint32_t>> rows(maps);  // the input row of each point, when reordered
    if (p.str("locality") == "tree") {
      for (size_t m = 0; m < maps; ++m) {
        std::unique_ptr<PointIndex> index = make_index(p.str("index"));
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
    // its memory for the first time (page faults, 3x the build on this VM
    // for small maps), which is not the cost of balancing.
    for (long long r = -1; r < p.integer("repetitions"); ++r) {
      indexes_.clear();  // one set alive at a time
      for (size_t m = 0; m < maps; ++m) indexes_.push_back(make_index(p.str("index")));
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

  Measurement run(const Params& p) override {
    const size_t maps = indexes_.size();
    const size_t q_count = size_t(p.integer("queries"));
    const size_t k = size_t(p.integer("k"));
    const float r2max = p.none("max_dist") ? std::numeric_limits<float>::infinity()
                                           : float(p.number("max_dist") * p.number("max_dist"));
    const bool all = p.str("spread") == "all";
    if (p.str("index_query") != "none")
      for (auto& index : indexes_) set_query_params(*index, p.str("index_query"));
    const std::vector<Vec3f> queries = random_points(q_count, kQuerySeed);
    auto map_of = [&](size_t q) { return all ? q % maps : 0; };

    PointIndex& first = *indexes_.front();
    const bool exact = first.exact();
    std::vector<std::vector<Neighbor>> answers(exact ? 0 : q_count);
    Measurement m;
    m.timings.resize(2);
    m.timings[kBalance] = balance_;
    QueryStats stats;
    Gathered gathered;  // of the first repetition: every one reads the same
    for (long long r = 0; r < p.integer("repetitions"); ++r) {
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
      m.timings[kQuery].push_back(seconds / double(q_count));
    }
    m.figures.resize(7);
    if (!exact) m.figures[kRecall] = recall_against_brute(answers, queries, map_of, k, r2max);
    if (first.counts_nodes()) m.figures[kNodes] = double(stats.nodes_visited) / double(q_count);
    if (first.counts_distances()) m.figures[kDistances] = double(stats.distances) / double(q_count);
    m.figures[kMemory] = double(memory_) / double(total_points_);
    m.figures[kPayloadBytes] = double(payload_bytes_) / double(total_points_);
    if (payload_ != 0) m.figures[kPower] = gathered.power / double(q_count);
    if (payload_ == 40 || payload_ == 28)
      m.figures[kFacing] = double(gathered.facing) / double(q_count);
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

class IndexSweep : public SweepKind {
 public:
  const std::vector<ParamDef>& params() const override { return index_sweep_params(); }
  const std::vector<std::string>& timings() const override {
    static const std::vector<std::string> t = {"balance", "query"};
    return t;
  }
  const std::vector<std::string>& figures() const override {
    static const std::vector<std::string> f = {"recall",         "nodes",         "distances",
                                               "memory_bytes",   "payload_bytes", "gathered_power",
                                               "gathered_facing"};
    return f;
  }

  void validate(const Params& p) const override {
    auto positive = [&](const char* name) {
      if (p.integer(name) < 1)
        throw UsageError(std::string(name) + " must be at least 1, got " + p.get(name).text +
                         at(p));
    };
    for (const char* name : {"repetitions", "points", "maps", "threads", "queries", "k"})
      positive(name);
    if (p.integer("points") > 1000000000)
      throw UsageError("points must be at most 1e9, got " + p.get("points").text + at(p));
    if (p.integer("maps") > p.integer("points"))
      throw UsageError("maps (" + p.get("maps").text + ") must not exceed points (" +
                       p.get("points").text + ")" + at(p));
    if (p.integer("seed") < 0) throw UsageError("seed must be >= 0" + at(p));
    if (p.str("spread") != "all" && p.str("spread") != "one")
      throw UsageError("spread must be all or one, got '" + p.str("spread") + "'" + at(p));
    const std::string& payload = p.str("payload");
    if (payload != "none" && payload != "40" && payload != "28" && payload != "16")
      throw UsageError("payload must be none, 40, 28 or 16, got '" + payload + "'" + at(p));
    if (p.str("locality") != "input" && p.str("locality") != "tree")
      throw UsageError("locality must be input or tree, got '" + p.str("locality") + "'" + at(p));
    if (!p.none("max_dist") && !(p.number("max_dist") >= 0))
      throw UsageError("max_dist must be >= 0 or \"none\"" + at(p));
    make_index(p.str("index"));  // UsageError listing the back ends
    if (p.str("index_query") != "none") {
      std::unique_ptr<PointIndex> index = make_index(p.str("index"));
      set_query_params(*index, p.str("index_query"));
    }
  }

  std::unique_ptr<SweepBuild> build(const Params& p) override {
    return std::make_unique<IndexSweepBuild>(p);
  }

  // A model, not a measurement: 80 ns per point per level of the trees'
  // depth to build, 2 us + 30 ns per neighbour per level to query.
  double estimate_seconds(const Params& p) const override {
    const double n = double(p.integer("points")), maps = double(p.integer("maps"));
    const double depth = std::log2(std::max(2.0, n / maps));
    const double reps = double(p.integer("repetitions"));
    const double threads = double(std::max(1LL, p.integer("threads")));
    const double build = 80e-9 * n * depth * (p.str("locality") == "tree" ? 2 : 1);
    const double query =
        double(p.integer("queries")) * (2e-6 + 30e-9 * double(p.integer("k")) * depth) / threads;
    return reps * (build + query);
  }
};

}  // namespace

const std::vector<ParamDef>& index_sweep_params() {
  static const std::vector<ParamDef> defs = {
      {"repetitions", T::integer, B::build, "3"}, {"points", T::integer, B::build, "100000"},
      {"maps", T::integer, B::build, "1"},        {"index", T::text, B::build, "jensen"},
      {"threads", T::integer, B::build, "0"},     {"seed", T::integer, B::build, "1"},
      {"payload", T::text, B::build, "none"},     {"locality", T::text, B::build, "input"},
      {"index_query", T::text, B::query, "none"}, {"queries", T::integer, B::query, "1000"},
      {"spread", T::text, B::query, "all"},       {"k", T::integer, B::query, "50"},
      {"max_dist", T::number, B::query, "none"},
  };
  return defs;
}

std::unique_ptr<SweepKind> make_index_sweep() {
  return std::make_unique<IndexSweep>();
}

}  // namespace pmlab
