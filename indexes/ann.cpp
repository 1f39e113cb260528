// ANN 1.1.2 (Arya & Mount; Debian libann-dev), used as its manual shows:
// ANNkd_tree or ANNbd_tree over an ANNpointArray, annkSearch for the k
// nearest, annkFRSearch (its fixed-radius k-NN) when a radius caps them.
//
// Not thread-safe: ANN keeps the state of a search in process globals
// (ANNkdDim, ANNkdQ, ANNkdPointMK, ANNkdFRSqRad, ANNptsVisited, ...), shared
// by every tree, so every search of every ANN index runs under one process-
// wide mutex and concurrent() is false. Builds use one global, KD_TRIVIAL
// (the shared empty leaf, allocated by the first tree built): it is made once
// under std::call_once, after which builds touch no shared state and run
// concurrently (ANN's kd_tree.cpp / bd_tree.cpp).
//
// ANNcoord and ANNdist are double in Debian's build: the tree searches a
// double copy of the points (ANN stores pointers to the caller's rows), and
// reported distances are ANN's own, rounded to float.
//
// Figures: ANN counts nodes and distances only when built with ANN_PERF
// (Debian's is not: its libANN.so exports no ann_Nvisit_* counters), so nodes
// are null. Points examined are counted by ANN in every build, though, for
// its annMaxPtsVisit limit: ANNptsVisited (annkSearch, public in ANNx.h) and
// ANNkdFRPtsVisited (annkFRSearch, exported but declared in ANN's private
// kd_fix_rad_search.h, so declared here). Each is the points of every leaf
// entered, each of which gets a distance (cut short once it exceeds the
// bound), the figure the other back ends report as distances.
#include <ANN/ANN.h>
#include <ANN/ANNperf.h>
#include <ANN/ANNx.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/shortest_text.h"
#include "indexes/eps_param.h"
#include "indexes/index.h"
#include "indexes/stacked_points.h"

// The fixed-radius search's count of points examined (see above).
extern int ANNkdFRPtsVisited;

namespace pmlab {

namespace {

static_assert(sizeof(ANNcoord) == sizeof(double) && sizeof(ANNdist) == sizeof(double),
              "Debian's ANN is built with double coordinates and distances");

// Every ANN search in the process, whichever tree it searches.
std::mutex& ann_mutex() {
  static std::mutex m;
  return m;
}

// Allocates KD_TRIVIAL, ANN's one shared empty leaf, before any build can race
// for it: a tree of no points allocates it and builds nothing else.
void make_trivial_leaf() {
  static std::once_flag once;
  std::call_once(once, [] { ANNkd_tree(0, 3, 1); });
}

struct Choice {
  const char* name;
  int value;
};

const Choice kSplits[] = {{"std", ANN_KD_STD},         {"midpt", ANN_KD_MIDPT},
                          {"fair", ANN_KD_FAIR},       {"sl_midpt", ANN_KD_SL_MIDPT},
                          {"sl_fair", ANN_KD_SL_FAIR}, {"suggest", ANN_KD_SUGGEST}};
const Choice kShrinks[] = {{"none", ANN_BD_NONE},
                           {"simple", ANN_BD_SIMPLE},
                           {"centroid", ANN_BD_CENTROID},
                           {"suggest", ANN_BD_SUGGEST}};

template <size_t N>
int choose(const Choice (&choices)[N], const std::string& key, const std::string& value) {
  std::string names;
  for (const Choice& c : choices) {
    if (value == c.name) return c.value;
    names += (names.empty() ? "" : ", ") + std::string(c.name);
  }
  throw UsageError("ann: " + key + " = '" + value + "': must be one of " + names);
}

// ANN's tree nodes, as laid out in its private kd_tree.h and bd_tree.h (a
// virtual base, then the members), for the memory estimate: ANN does not
// report its tree's size.
struct LeafLayout {
  void* vptr;
  int n_pts;
  ANNidx* bkt;
};
struct SplitLayout {
  void* vptr;
  int cut_dim;
  ANNcoord cut_val;
  ANNcoord cd_bnds[2];
  void* child[2];
};
struct ShrinkLayout {
  void* vptr;
  int n_bnds;
  ANNorthHalfSpace* bnds;
  void* child[2];
};

// Bytes glibc's malloc takes for one allocation of `size` (each ANN node is
// its own `new`): an 8-byte header, 16-byte alignment, 32 bytes at least.
size_t malloc_chunk(size_t size) {
  return std::max<size_t>(32, (size + 8 + 15) & ~size_t(15));
}

class AnnIndex final : public PointIndex {
 public:
  AnnIndex(bool bd, std::string split, std::string shrink, int bucket)
      : bd_(bd), split_(std::move(split)), shrink_(std::move(shrink)), bucket_(bucket) {}

  void build(const Vec3f* points, size_t n) override {
    tree_.reset();
    coords_.clear();
    rows_.clear();
    n_ = n;
    memory_ = 0;
    if (n == 0)
      return;  // answers nothing: ANN builds no root over 0 points and a search would crash
    if (n > size_t(INT_MAX)) throw InputError("ann: ANN indexes at most 2^31-1 points");
    // ANN keeps pointers to the rows: our own copy, as doubles.
    coords_.resize(3 * n);
    rows_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) coords_[3 * i + d] = points[i][d];
      rows_[i] = &coords_[3 * i];
    }
    const auto shrink = ANNshrinkRule(choose(kShrinks, "shrink", shrink_));
    const auto split = ANNsplitRule(choose(kSplits, "split", split_));
    if (!survives_stacked_points(split, shrink)) refuse_stacked(points, n);
    make_trivial_leaf();
    if (bd_)
      tree_ = std::make_unique<ANNbd_tree>(rows_.data(), int(n), 3, bucket_, split, shrink);
    else
      tree_ = std::make_unique<ANNkd_tree>(rows_.data(), int(n), 3, bucket_, split);
    memory_ = estimate_memory();
  }

  void set_query_params(SpecReader& params) override { eps_ = read_eps(params, "ann"); }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    const int kk = int(std::min(k, n_));  // annkSearch aborts the process when k > n
    if (kk == 0 || !(r2max >= 0)) return;
    thread_local std::vector<ANNidx> ids;
    thread_local std::vector<ANNdist> dists;
    ids.resize(size_t(kk));
    dists.resize(size_t(kk));
    ANNcoord query[3] = {q.x, q.y, q.z};
    {
      std::lock_guard<std::mutex> lock(ann_mutex());
      if (std::isinf(r2max)) {
        tree_->annkSearch(query, kk, ids.data(), dists.data(), eps_);
        stats.distances += uint64_t(ANNptsVisited);
      } else {
        // annkFRSearch keeps dist <= sqRad on ANN's double distance, which
        // can differ from the float distance every other back end (and the
        // ground truth) computes by an ulp or two: it searches a little
        // wider, and the filter below keeps what is <= r2max in float.
        tree_->annkFRSearch(query, widened(r2max), kk, ids.data(), dists.data(), eps_);
        stats.distances += uint64_t(ANNkdFRPtsVisited);
      }
    }
    out.reserve(size_t(kk));
    // Fewer than k within the radius: the rest are ANN_NULL_IDX at ANN_DIST_INF.
    for (int i = 0; i < kk; ++i) {
      if (ids[size_t(i)] == ANN_NULL_IDX) continue;
      const float d2 = dist2(ids[size_t(i)], q);
      if (d2 <= r2max) out.push_back({uint32_t(ids[size_t(i)]), d2});
    }
  }

  // ANN's way to every point in a ball: annkFRSearch with k = 0 counts them,
  // then again with k = that count fetches them.
  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0 || !(r2max >= 0)) return;
    thread_local std::vector<ANNidx> ids;
    thread_local std::vector<ANNdist> dists;
    ANNcoord query[3] = {q.x, q.y, q.z};
    const double sq_rad = widened(r2max);  // as in knn
    int found = 0;
    {
      // eps 0 whatever the query parameter: radius() promises every point.
      std::lock_guard<std::mutex> lock(ann_mutex());
      found = tree_->annkFRSearch(query, sq_rad, 0, nullptr, nullptr, 0.0);
      stats.distances += uint64_t(ANNkdFRPtsVisited);
      if (found > 0) {
        ids.resize(size_t(found));
        dists.resize(size_t(found));
        tree_->annkFRSearch(query, sq_rad, found, ids.data(), dists.data(), 0.0);
        stats.distances += uint64_t(ANNkdFRPtsVisited);
      }
    }
    out.reserve(size_t(found));
    for (int i = 0; i < found; ++i) {
      if (ids[size_t(i)] == ANN_NULL_IDX) continue;
      const float d2 = dist2(ids[size_t(i)], q);
      if (d2 <= r2max) out.push_back({uint32_t(ids[size_t(i)]), d2});
    }
  }

  // A squared radius a little beyond r2max (relative 1e-5, far above the
  // float rounding of a distance), so that ANN's double distances cannot
  // drop a point whose float distance is <= r2max.
  static double widened(float r2max) {
    return double(std::nextafter(r2max, INFINITY)) * (1 + 1e-5) + 1e-30;
  }
  // The float distance the interface reports, from the stored coordinates
  // (exact copies of the caller's floats).
  float dist2(ANNidx id, const Vec3f& q) const {
    const double* c = &coords_[3 * size_t(id)];
    return length_squared(Vec3f(float(c[0]), float(c[1]), float(c[2])) - q);
  }

  size_t memory_bytes() const override { return memory_; }
  bool exact() const override { return eps_ == 0; }
  bool concurrent() const override { return false; }
  bool counts_nodes() const override { return false; }
  std::string library() const override { return "ANN " ANNversion; }
  std::string name() const override { return "ann"; }
  std::string spec() const override {
    return std::string("ann:tree=") + (bd_ ? "bd" : "kd") + ",split=" + split_ +
           (bd_ ? ",shrink=" + shrink_ : "") + ",bucket=" + std::to_string(bucket_) +
           ",eps=" + shortest_text(eps_);
  }

 private:
  // ANN 1.1.2 recurses without end (until the stack overflows, or for ever)
  // on some rules when more than `bucket` points share one position: the cell
  // or box it splits or shrinks never gets smaller (midpt, and the simple
  // shrinking rule, also suggest's). Tried on 1 x 500, 50 x 20 and 50 x 2
  // stacked points at bucket 1: std, sl_midpt, with no or centroid shrinking,
  // always finished; the others are refused such input, with a message, at
  // the cost of a sort.
  bool survives_stacked_points(ANNsplitRule split, ANNshrinkRule shrink) const {
    const bool safe_split =
        split == ANN_KD_STD || split == ANN_KD_SL_MIDPT || split == ANN_KD_SUGGEST;
    return safe_split && (!bd_ || shrink == ANN_BD_NONE || shrink == ANN_BD_CENTROID);
  }

  void refuse_stacked(const Vec3f* points, size_t n) const {
    const Stacked most = most_stacked(points, n);
    if (most.count > size_t(bucket_))
      throw InputError("ann: " + describe_stacked(most) +
                       ", more than bucket=" + std::to_string(bucket_) + ": ANN's " + spec() +
                       " may never finish its build on these; use split=sl_midpt with "
                       "shrink=none or shrink=centroid, or a larger bucket");
  }

  // The shortest text that reads back as eps_ ("0", "0.5", "1e-09").

  // Our copy of the points, exactly; the tree from ANN's own node counts
  // (getStats: leaves, trivial leaves, splitting and shrinking nodes) times
  // the node sizes of its layout, each node a malloc chunk of its own, plus
  // its index array and bounding box. getStats does not say how many
  // half-spaces (1 to 6) a shrinking node's list holds: 3 are counted, about
  // the mean of ANN's own Dump() of 1e5 uniform points (3.1 with the simple
  // rule, 2.3 with the centroid one). tests/indexes/ann_cgal_test.cpp checks
  // the estimate against what malloc gave the build.
  size_t estimate_memory() const {
    ANNkdStats st;
    tree_->getStats(st);
    const size_t leaves = size_t(st.n_lf - st.n_tl);  // every trivial leaf is KD_TRIVIAL
    size_t bytes = coords_.capacity() * sizeof(double) + rows_.capacity() * sizeof(ANNpoint);
    bytes += n_ * sizeof(ANNidx) + 2 * malloc_chunk(3 * sizeof(ANNcoord));
    bytes += leaves * malloc_chunk(sizeof(LeafLayout));
    bytes += size_t(st.n_spl) * malloc_chunk(sizeof(SplitLayout));
    bytes += size_t(st.n_shr) *
             (malloc_chunk(sizeof(ShrinkLayout)) + malloc_chunk(3 * sizeof(ANNorthHalfSpace)));
    return bytes;
  }

  bool bd_;
  std::string split_, shrink_;
  int bucket_;
  double eps_ = 0;
  size_t n_ = 0;
  size_t memory_ = 0;
  std::vector<ANNcoord> coords_;
  std::vector<ANNpoint> rows_;
  std::unique_ptr<ANNkd_tree> tree_;  // ANNbd_tree derives from it
};

}  // namespace

std::unique_ptr<PointIndex> make_ann(SpecReader& params) {
  const std::string tree = params.string("tree", "kd", "kd (ANNkd_tree) or bd (ANNbd_tree)");
  if (tree != "kd" && tree != "bd")
    throw UsageError("ann: tree = '" + tree + "': must be kd or bd");
  const std::string split = params.string(
      "split", "suggest",
      "splitting rule: std, midpt, sl_midpt, suggest (= sl_midpt); fair, sl_fair refused");
  choose(kSplits, "split", split);
  // ANN 1.1.2's fair rules never finish building over collinear points (two
  // coordinates constant, even all distinct: stack overflow), which no cheap
  // check of the input can rule out in every cell.
  if (split == "fair" || split == "sl_fair")
    throw UsageError("ann: split = " + split +
                     ": refused, ANN 1.1.2's fair rules overflow the stack on collinear points; "
                     "use std, midpt, sl_midpt or suggest");
  const std::string shrink = params.string(
      "shrink", "suggest", "bd trees' shrinking rule: none, simple, centroid, suggest");
  choose(kShrinks, "shrink", shrink);
  const long bucket = params.integer("bucket", 1, "points per leaf at most");
  if (bucket < 1 || bucket > INT_MAX)
    throw UsageError("ann: bucket = " + std::to_string(bucket) + ": must be at least 1");
  return std::make_unique<AnnIndex>(tree == "bd", split, shrink, int(bucket));
}

}  // namespace pmlab
