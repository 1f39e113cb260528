// Boost.Geometry's R-tree (Boost 1.74, header-only) over (point, id) values,
// used as its documentation shows: the packing constructor (Boost's bulk load,
// "something between STR and TGS" in its pack_create.hpp) or one insert per
// point, and query() with bgi::nearest / bgi::intersects predicates.
//
// The splitting algorithm and the node size are template parameters, so a
// fixed set is instantiated (kNodes). A packed tree does not depend on the
// algorithm (packing reads only the node size): `build=insert` is what makes
// rstar, quadratic and linear differ.
//
// The radius cap: `nearest(q, k) && satisfies(...)` would not prune (a value
// predicate is checked in leaves only), so the k nearest inside the ball's
// bounding box are asked for (`intersects(box) && nearest(q, k)`: Boost skips
// every node whose box misses it) and those beyond the ball dropped. The box
// is rounded outwards, so every point within r2max is in it. The query
// iterator (qbegin(nearest(q, k)) stopped at the first point beyond the cap)
// is as exact and was measured slower: 2x at k = 50, 15-60x at k = 500
// (docs/indexes.md).
//
// Concurrent const queries: Boost's documentation says nothing either way;
// in 1.74 query() is const and its visitors keep their state (the active
// branch lists, the k best) in locals, allocating nothing through the tree,
// so concurrent queries on a built tree share only reads (tested in
// tests/indexes/rtree_test.cpp).

// GCC 12 sees Boost's static vectors (varray) as maybe uninitialized where
// std::sort and the heap functions read them after they were filled: a false
// positive inside Boost's headers, silenced for this file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// Boost 1.74's geometry headers include one it deprecated itself
// (boost/detail/no_exceptions_support.hpp): no note about it in every build.
#define BOOST_ALLOW_DEPRECATED_HEADERS

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/point.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>
#include <boost/version.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "base/error.h"
#include "indexes/index.h"

namespace pmlab {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using BPoint = bg::model::point<float, 3, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;
using Value = std::pair<BPoint, uint32_t>;

// Boost does not report the tree's size: every byte its nodes take goes
// through this allocator (the rtree's Allocator argument, rebound by Boost to
// its node types), so memory_bytes() is what the tree holds. The packing's
// temporaries use Boost's default temporary allocator and are not kept.
// Queries allocate nothing through it (their containers are their own).
template <class T>
struct CountingAllocator {
  using value_type = T;
  size_t* bytes;

  explicit CountingAllocator(size_t* b) noexcept : bytes(b) {}
  template <class U>
  CountingAllocator(const CountingAllocator<U>& o) noexcept : bytes(o.bytes) {}
  template <class U>
  struct rebind {
    using other = CountingAllocator<U>;
  };

  T* allocate(size_t n) {
    T* p = std::allocator<T>().allocate(n);
    *bytes += n * sizeof(T);
    return p;
  }
  void deallocate(T* p, size_t n) noexcept {
    *bytes -= n * sizeof(T);
    std::allocator<T>().deallocate(p, n);
  }
  template <class U>
  bool operator==(const CountingAllocator<U>& o) const noexcept {
    return bytes == o.bytes;
  }
  template <class U>
  bool operator!=(const CountingAllocator<U>& o) const noexcept {
    return bytes != o.bytes;
  }
};

// The node sizes instantiated: Boost's max elements per node is a template
// argument (min elements: Boost's default, 30 % of the max).
constexpr long kNodes[] = {8, 16, 32, 64};

inline BPoint to_point(const Vec3f& v) {
  return BPoint(v.x, v.y, v.z);
}
inline Vec3f to_vec(const BPoint& p) {
  return {bg::get<0>(p), bg::get<1>(p), bg::get<2>(p)};
}

// The bounding box of the ball of squared radius r2max around q, rounded
// outwards in double so that no point within r2max (by the float distance
// the interface uses) falls outside it: a point outside is farther than
// sqrt(r2max) * (1 + 1e-6) on one axis, more than the float rounding of
// dx^2 + dy^2 + dz^2 can make up.
BBox ball_box(const Vec3f& q, float r2max) {
  const double r = std::sqrt(double(r2max)) * (1 + 1e-6);
  BPoint lo, hi;
  auto down = [](double v) { return std::nextafter(float(v), -INFINITY); };
  auto up = [](double v) { return std::nextafter(float(v), INFINITY); };
  bg::set<0>(lo, down(q.x - r)), bg::set<1>(lo, down(q.y - r)), bg::set<2>(lo, down(q.z - r));
  bg::set<0>(hi, up(q.x + r)), bg::set<1>(hi, up(q.y + r)), bg::set<2>(hi, up(q.z + r));
  return BBox(lo, hi);
}

// Boost's output iterator: each value found goes straight into `out` as
// (id, float dist2) when within the cap (no copy of the values in between).
inline auto into(const Vec3f& q, float r2max, std::vector<Neighbor>& out) {
  return boost::make_function_output_iterator([&q, r2max, &out](const Value& v) {
    const float d2 = length_squared(to_vec(v.first) - q);
    if (d2 <= r2max) out.push_back({v.second, d2});
  });
}

template <class Params>
class RtreeIndex final : public PointIndex {
 public:
  using Tree = bgi::rtree<Value, Params, bgi::indexable<Value>, bgi::equal_to<Value>,
                          CountingAllocator<Value>>;

  RtreeIndex(std::string algo, long node, bool pack)
      : algo_(std::move(algo)), node_(node), pack_(pack) {}

  void build(const Vec3f* points, size_t n) override {
    built_.reset();
    n_ = n;
    std::vector<Value> values(n);
    for (size_t i = 0; i < n; ++i) values[i] = {to_point(points[i]), uint32_t(i)};
    built_ = std::make_unique<Built>();
    CountingAllocator<Value> alloc(&built_->bytes);
    if (pack_) {
      built_->tree.emplace(values.begin(), values.end(), Params(), bgi::indexable<Value>(),
                           bgi::equal_to<Value>(), alloc);
    } else {
      built_->tree.emplace(Params(), bgi::indexable<Value>(), bgi::equal_to<Value>(), alloc);
      for (const Value& v : values) built_->tree->insert(v);
    }
  }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0 || k == 0 || !(r2max >= 0)) return;  // Boost asserts k > 0; NaN finds nothing
    const Tree& tree = *built_->tree;
    const BPoint p = to_point(q);
    const unsigned kk = unsigned(std::min<size_t>(k, n_));
    out.reserve(kk);
    auto sink = into(q, r2max, out);
    if (std::isinf(r2max))
      tree.query(bgi::nearest(p, kk), sink);
    else
      tree.query(bgi::intersects(ball_box(q, r2max)) && bgi::nearest(p, kk), sink);
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0 || !(r2max >= 0)) return;
    auto sink = into(q, r2max, out);
    if (std::isinf(r2max))
      std::copy(built_->tree->begin(), built_->tree->end(), sink);
    else
      built_->tree->query(bgi::intersects(ball_box(q, r2max)), sink);
  }

  // The leaves' order, as the tree's own iterator walks them.
  std::vector<uint32_t> order() const override {
    std::vector<uint32_t> ids;
    if (!built_ || n_ == 0) return ids;
    ids.reserve(n_);
    for (const Value& v : *built_->tree) ids.push_back(v.second);
    return ids;
  }
  size_t memory_bytes() const override { return built_ ? built_->bytes : 0; }
  bool counts_nodes() const override { return false; }      // inside Boost's visitors
  bool counts_distances() const override { return false; }  // likewise
  std::string name() const override { return "rtree"; }
  std::string library() const override {
    return "Boost.Geometry " + std::to_string(BOOST_VERSION / 100000) + "." +
           std::to_string(BOOST_VERSION / 100 % 1000);
  }
  std::string spec() const override {
    return "rtree:algo=" + algo_ + ",build=" + (pack_ ? "pack" : "insert") +
           ",node=" + std::to_string(node_);
  }

 private:
  // The counter and the tree that allocates through it, together, so the
  // allocator's pointer stays valid whatever happens to the index object.
  struct Built {
    size_t bytes = 0;
    std::optional<Tree> tree;
    ~Built() { tree.reset(); }  // frees through the counter, which outlives it
  };

  std::string algo_;
  long node_;
  bool pack_;
  size_t n_ = 0;
  std::unique_ptr<Built> built_;
};

// Boost's algorithms with their default min elements (30 % of the max) and,
// for rstar, its default reinsertion and overlap-cost settings.
template <size_t N>
using Rstar = bgi::rstar<N>;
template <size_t N>
using Quadratic = bgi::quadratic<N>;
template <size_t N>
using Linear = bgi::linear<N>;

template <template <size_t> class Algo>
std::unique_ptr<PointIndex> make_sized(const std::string& algo, long node, bool pack) {
  switch (node) {
    case 8:
      return std::make_unique<RtreeIndex<Algo<8>>>(algo, node, pack);
    case 16:
      return std::make_unique<RtreeIndex<Algo<16>>>(algo, node, pack);
    case 32:
      return std::make_unique<RtreeIndex<Algo<32>>>(algo, node, pack);
    default:
      return std::make_unique<RtreeIndex<Algo<64>>>(algo, node, pack);
  }
}

}  // namespace

std::unique_ptr<PointIndex> make_rtree(SpecReader& params) {
  const std::string algo = params.string(
      "algo", "rstar", "node splitting: rstar, quadratic or linear (used by build=insert only)");
  const std::string build = params.string(
      "build", "pack", "pack (Boost's bulk-loading constructor) or insert (one point at a time)");
  const long node = params.integer("node", 16, "max elements per node: 8, 16, 32 or 64");
  if (build != "pack" && build != "insert")
    throw UsageError("rtree: build = '" + build + "': must be pack or insert");
  bool known = false;
  std::string nodes;
  for (long n : kNodes) {
    known = known || n == node;
    nodes += (nodes.empty() ? "" : ", ") + std::to_string(n);
  }
  if (!known)
    throw UsageError("rtree: node = " + std::to_string(node) +
                     ": a compiled-in size is needed (known: " + nodes + ")");
  const bool pack = build == "pack";
  if (algo == "rstar") return make_sized<Rstar>(algo, node, pack);
  if (algo == "quadratic") return make_sized<Quadratic>(algo, node, pack);
  if (algo == "linear") return make_sized<Linear>(algo, node, pack);
  throw UsageError("rtree: algo = '" + algo + "': must be rstar, quadratic or linear");
}

}  // namespace pmlab
