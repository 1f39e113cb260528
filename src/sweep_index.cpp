// Kind `index`: N random points split into M maps of N/M points, each
// uniform in its own unit cube (the paper's Figure 7), indexed by one back
// end; k-NN queries spread over the maps or all in one (sweep_config.h).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "build_indexes.h"
#include "error.h"
#include "points_csv.h"
#include "registry.h"
#include "stopwatch.h"
#include "sweep.h"

namespace pmlab {

namespace {

constexpr uint64_t kQuerySeed = 2;  // queries differ from the points (seed 1 by default)
constexpr float kTieTolerance = 1e-6f;

enum Timing { kBalance, kQuery };
enum Figure { kRecall, kNodes, kDistances, kMemory };

using B = ParamRole;
using T = ParamType;

std::string at(const Params& p) {
  return " (point " + p.describe() + ")";
}

// Map m's seed: different streams for different maps and seeds.
uint64_t map_seed(uint64_t seed, size_t m) {
  return seed * 0x9e3779b97f4a7c15ull + m;
}

size_t map_points(size_t n, size_t maps, size_t m) {
  return n / maps + (m < n % maps ? 1 : 0);
}

// Fraction of the true neighbours found (ties at the k-th distance count).
double recall(const std::vector<Neighbor>& found, const std::vector<Neighbor>& truth) {
  if (truth.empty()) return 1;
  float kth = 0;
  for (const Neighbor& t : truth) kth = std::max(kth, t.dist2);
  const float bound = kth + kth * kTieTolerance;
  const size_t hits = size_t(std::count_if(found.begin(), found.end(),
                                           [&](const Neighbor& f) { return f.dist2 <= bound; }));
  return double(std::min(hits, truth.size())) / double(truth.size());
}

class IndexSweepBuild : public SweepBuild {
 public:
  explicit IndexSweepBuild(const Params& p)
      : threads_(tbb::global_control::max_allowed_parallelism, size_t(p.integer("threads"))) {
    const size_t n = size_t(p.integer("points")), maps = size_t(p.integer("maps"));
    const uint64_t seed = uint64_t(p.integer("seed"));
    for (size_t m = 0; m < maps; ++m)
      points_.push_back(random_points(map_points(n, maps, m), map_seed(seed, m)));
    for (long long r = 0; r < p.integer("repetitions"); ++r) {
      indexes_.clear();  // one set alive at a time
      for (size_t m = 0; m < maps; ++m) indexes_.push_back(make_index(p.str("index")));
      std::vector<IndexBuild> list;
      for (size_t m = 0; m < maps; ++m)
        list.push_back({indexes_[m].get(), points_[m].data(), points_[m].size()});
      Stopwatch watch;
      build_indexes(list);
      balance_.push_back(watch.seconds());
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
    for (long long r = 0; r < p.integer("repetitions"); ++r) {
      struct Scratch {
        std::vector<Neighbor> out;
        QueryStats stats;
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
          s.seconds += watch.seconds();
          if (!exact && r == 0) answers[q] = s.out;
        }
      });
      double seconds = 0;
      for (const Scratch& s : scratch) {
        seconds += s.seconds;
        if (r == 0) stats += s.stats;
      }
      m.timings[kQuery].push_back(seconds / double(q_count));
    }
    m.figures.resize(4);
    if (!exact) m.figures[kRecall] = recall_against_brute(answers, queries, map_of, k, r2max);
    if (first.counts_nodes()) m.figures[kNodes] = double(stats.nodes_visited) / double(q_count);
    if (first.counts_distances()) m.figures[kDistances] = double(stats.distances) / double(q_count);
    m.figures[kMemory] = double(memory_) / double(total_points_);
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
  std::vector<double> balance_;
  size_t memory_ = 0, total_points_ = 0;
};

class IndexSweep : public SweepKind {
 public:
  const std::vector<ParamDef>& params() const override { return index_sweep_params(); }
  const std::vector<std::string>& timings() const override {
    static const std::vector<std::string> t = {"balance", "query"};
    return t;
  }
  const std::vector<std::string>& figures() const override {
    static const std::vector<std::string> f = {"recall", "nodes", "distances", "memory_bytes"};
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
    const double build = 80e-9 * n * depth;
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
