// CGAL 5.5's dD Spatial Searching (Debian libcgal-dev, header-only): a
// Kd_tree over points carrying their ids, as CGAL's "points with info"
// example does (a tuple of Point_3 and id, Search_traits_adapter with
// Nth_of_tuple_property_map), Orthogonal_k_neighbor_search for the k nearest
// and a Fuzzy_sphere range search for radius().
//
// Float coordinates (Simple_cartesian<float>): the input is float, so the
// tree holds it as given, computes distances as brute does, in float, and
// stores 16 bytes per point instead of 32.
//
// Thread safety: the tree is built eagerly in build() (tree.build()); left to
// the first query, CGAL builds it there, under a mutex but outside the build
// time. After it, searches only read the tree: CGAL's own parallel example
// runs Orthogonal_k_neighbor_search from many threads on one built tree
// ("Neighbor search can be instantiated from several threads at the same
// time", doc.cgal.org/5.5/Spatial_searching, parallel_kdtree.cpp).
//
// The radius cap of knn(): the k search, then the points beyond r2max
// dropped. Faster than the incremental search stopped at r or at k, measured
// with pmlab-bench's CgalCap (k = 50, r holding about 25 points, uniform
// points, CPU time per query, median of 5): 5.05 against 13.0 us at 1e5
// points, 7.22 against 16.1 us at 1e6. (A Fuzzy_sphere range search returns
// every point in r, unordered, so it cannot answer a k-NN capped at r with
// more than k points inside.)
#include <CGAL/Euclidean_distance.h>
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <CGAL/version.h>

#include <algorithm>
#include <boost/tuple/tuple.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/shortest_text.h"
#include "indexes/eps_param.h"
#include "indexes/index.h"
#include "indexes/stacked_points.h"

namespace pmlab {

namespace {

using Kernel = CGAL::Simple_cartesian<float>;
using Point = Kernel::Point_3;
using PointAndId = boost::tuple<Point, uint32_t>;
using BaseTraits = CGAL::Search_traits_3<Kernel>;
using Traits =
    CGAL::Search_traits_adapter<PointAndId, CGAL::Nth_of_tuple_property_map<0, PointAndId>,
                                BaseTraits>;
using Distance = CGAL::Distance_adapter<PointAndId, CGAL::Nth_of_tuple_property_map<0, PointAndId>,
                                        CGAL::Euclidean_distance<BaseTraits>>;

// A Fuzzy_sphere that counts what the range search asks of it: a point's
// distance (contains) and a child cell entered (inner_range_intersects true;
// a cell wholly inside the sphere is reported without entering it).
struct CountingSphere {
  CGAL::Fuzzy_sphere<Traits> sphere;
  uint64_t* distances;
  uint64_t* nodes;

  bool contains(const PointAndId& p) const {
    ++*distances;
    return sphere.contains(p);
  }
  template <class Rectangle>
  bool inner_range_intersects(const Rectangle& r) const {
    const bool in = sphere.inner_range_intersects(r);
    *nodes += in;
    return in;
  }
  template <class Rectangle>
  bool outer_range_contains(const Rectangle& r) const {
    return sphere.outer_range_contains(r);
  }
};

// The most coincident points the sliding_midpoint build is given.
constexpr size_t kMaxStacked = 2000;

template <class Splitter>
class CgalIndex final : public PointIndex {
  using Tree = CGAL::Kd_tree<Traits, Splitter>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits, Distance, Splitter, Tree>;

 public:
  CgalIndex(std::string split, unsigned bucket) : split_(std::move(split)), bucket_(bucket) {}

  void build(const Vec3f* points, size_t n) override {
    tree_.reset();
    n_ = n;
    memory_ = 0;
    if (n == 0) return;  // answers nothing: CGAL asserts a tree has points
    if (n > size_t(UINT32_MAX) - 1) throw InputError("cgal: ids are 32-bit: at most 2^32-2 points");
    // CGAL 5.5's sliding_midpoint splits a cell of coincident points by
    // cutting one point off a level: 1e5 points at one position overflowed
    // the stack (measured), and a cluster of m costs m^2. Refused beyond a
    // depth that is safe and quick. Counted here, before the build (59 ms of
    // a 1e6-point build, about a sixth), not by a guard on CGAL's splitter at
    // the node that meets the cluster: an exception thrown there leaks the
    // tree's bounding box (Kd_tree deletes it only once built).
    if (split_ == "sliding_midpoint") {
      const Stacked most = most_stacked(points, n);
      if (most.count > kMaxStacked)
        throw InputError("cgal: " + describe_stacked(most) + ", more than " +
                         std::to_string(kMaxStacked) + ": CGAL's sliding_midpoint build " +
                         "recurses once a coincident point (remove the duplicates, or use "
                         "another back end)");
    }
    std::vector<PointAndId> items;
    items.reserve(n);
    for (size_t i = 0; i < n; ++i)
      items.emplace_back(Point(points[i].x, points[i].y, points[i].z), uint32_t(i));
    tree_ = std::make_unique<Tree>(items.begin(), items.end(), Splitter(bucket_));
    tree_->build();
    memory_ = estimate_memory();
  }

  void set_query_params(SpecReader& params) override { eps_ = read_eps(params, "cgal"); }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    const size_t kk = std::min(k, n_);
    if (kk == 0) return;
    Search search(*tree_, Point(q.x, q.y, q.z), unsigned(kk), float(eps_), true, Distance(), false);
    for (const auto& [item, d2] : search)
      if (d2 <= r2max) out.push_back({boost::get<1>(item), d2});
    stats.nodes_visited += uint64_t(search.internals_visited()) + uint64_t(search.leafs_visited());
    stats.distances += uint64_t(search.items_visited());
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0 || !(r2max >= 0)) return;
    // Fuzzy_sphere keeps dist^2 <= r * r (contains) but takes r, whose square
    // may round below r2max: the next float up, then the filter on the
    // distance itself, keeps exactly dist2 <= r2max. eps = 0 here: radius()
    // is exact whatever eps says (as the interface's callers expect of it).
    const Vec3f centre = q;
    uint64_t nodes = 1;  // the root
    CountingSphere sphere{CGAL::Fuzzy_sphere<Traits>(Point(q.x, q.y, q.z),
                                                     std::nextafter(std::sqrt(r2max), INFINITY)),
                          &stats.distances, &nodes};
    thread_local std::vector<PointAndId> found;
    found.clear();
    tree_->search(std::back_inserter(found), sphere);
    stats.nodes_visited += nodes;
    out.reserve(found.size());
    for (const PointAndId& item : found) {
      const Point& p = boost::get<0>(item);
      const float d2 = length_squared(Vec3f(p.x(), p.y(), p.z()) - centre);
      if (d2 <= r2max) out.push_back({boost::get<1>(item), d2});
    }
  }

  size_t memory_bytes() const override { return memory_; }
  bool exact() const override { return eps_ == 0; }
  std::string library() const override { return "CGAL " CGAL_VERSION_STR; }
  std::string name() const override { return "cgal"; }
  std::string spec() const override {
    return "cgal:split=" + split_ + ",bucket=" + std::to_string(bucket_) +
           ",eps=" + shortest_text(eps_);
  }

 private:
  // CGAL reports no memory: the tree's copy of the points (n items), its
  // vector of n item pointers (cleared after the build but not freed), its
  // nodes, counted by walking from the root, times their sizes (held in
  // deques: block overhead not counted), and its bounding box.
  size_t estimate_memory() const {
    size_t leaves = 0, internals = 0;
    std::vector<typename Tree::Node_const_handle> stack = {tree_->root()};
    while (!stack.empty()) {
      typename Tree::Node_const_handle node = stack.back();
      stack.pop_back();
      if (node->is_leaf()) {
        ++leaves;
      } else {
        ++internals;
        const auto* in = static_cast<typename Tree::Internal_node_const_handle>(node);
        stack.push_back(in->lower());
        stack.push_back(in->upper());
      }
    }
    return n_ * (sizeof(PointAndId) + sizeof(const PointAndId*)) +
           leaves * sizeof(typename Tree::Leaf_node) +
           internals * sizeof(typename Tree::Internal_node) +
           sizeof(CGAL::Kd_tree_rectangle<float, CGAL::Dimension_tag<3>>);
  }

  std::string split_;
  unsigned bucket_;
  double eps_ = 0;
  size_t n_ = 0;
  size_t memory_ = 0;
  std::unique_ptr<Tree> tree_;
};

template <class Splitter>
std::unique_ptr<PointIndex> make(const std::string& split, unsigned bucket) {
  return std::make_unique<CgalIndex<Splitter>>(split, bucket);
}

}  // namespace

std::unique_ptr<PointIndex> make_cgal(SpecReader& params) {
  const std::string split = params.string(
      "split", "sliding_midpoint",
      "splitter: sliding_midpoint (CGAL's others refused: their builds overflow the stack or "
      "read out of bounds on duplicate points)");
  const long bucket = params.integer("bucket", 10, "points per leaf at most");
  if (bucket < 1 || bucket > long(UINT32_MAX))
    throw UsageError("cgal: bucket = " + std::to_string(bucket) + ": must be at least 1");
  const unsigned b = unsigned(bucket);
  if (split == "sliding_midpoint") return make<CGAL::Sliding_midpoint<Traits>>(split, b);
  // CGAL 5.5's sliding_fair reads a coordinate at index -1 when every point
  // of a cell coincides (Point_container.h, balanced_sliding_fair: the
  // widest axis of a cell of zero extent is -1), found by UBSan on the
  // conformance suite's duplicate sets; below bucket 3 it also overflowed
  // the stack there.
  if (split == "sliding_fair")
    throw UsageError(
        "cgal: split = sliding_fair: refused, CGAL 5.5's build reads out of bounds "
        "on coincident points; use sliding_midpoint");
  // CGAL 5.5's build recurses without end (stack overflow) with these on
  // inputs of the conformance suite (tests/indexes/index_test.cpp): each
  // crashed on its hard cases at bucket = 1, median_of_rectangle only there,
  // the others at the default 10 too (duplicate sets): a cut at a median or
  // a midpoint need not separate equal points. sliding_midpoint passed every
  // case at buckets 1 and 10.
  for (const char* broken : {"median_of_max_spread", "fair", "median_of_rectangle",
                             "midpoint_of_max_spread", "midpoint_of_rectangle"})
    if (split == broken)
      throw UsageError("cgal: split = " + split +
                       ": refused, CGAL 5.5's build overflows the stack with it on duplicate "
                       "points; use sliding_midpoint");
  throw UsageError("cgal: split = '" + split + "': must be sliding_midpoint");
}

}  // namespace pmlab
