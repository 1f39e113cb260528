// The one question every spatial index back end answers: the k nearest points
// to q within a squared radius. Build parameters (the spec string given to
// make_index) are separate from query parameters (set_query_params), as in
// ann-benchmarks, so one build serves a sweep of query settings.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/spec.h"
#include "base/vec3.h"

namespace pmlab {

struct Neighbor {
  uint32_t id;  // the point's row in the build input, whatever the back end's storage order
  float dist2;  // squared distance to the query
};

// Counts of one or more queries, summed by the caller. A back end whose
// library hides a figure says so through PointIndex::counts_nodes() /
// counts_distances(); such a figure is reported as null, never as 0.
struct QueryStats {
  uint64_t queries = 0;
  uint64_t nodes_visited = 0;  // tree nodes (or BVH nodes) entered
  uint64_t distances = 0;      // point-to-query distances computed

  QueryStats& operator+=(const QueryStats& o) {
    queries += o.queries, nodes_visited += o.nodes_visited, distances += o.distances;
    return *this;
  }
};

class PointIndex {
 public:
  virtual ~PointIndex() = default;

  // Builds over points[0..n-1]. Back ends may keep a pointer to the points
  // (nanoflann's adaptor avoids a copy): they must outlive the index and stay
  // unchanged. A back end may store its own reordered copy; order() says how.
  virtual void build(const Vec3f* points, size_t n) = 0;

  // Query parameters (e.g. FLANN's checks): read from the reader what this
  // back end takes; the registry rejects the rest. Default: none.
  virtual void set_query_params(SpecReader& params) { (void)params; }

  // Replaces `out` with the min(k, n) nearest points whose squared distance
  // is <= r2max, in no particular order. Thread-safe after build().
  virtual void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
                   QueryStats& stats) const = 0;
  // Replaces `out` with every point whose squared distance is <= r2max.
  virtual void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
                      QueryStats& stats) const = 0;

  // Storage order: order()[slot] is the input row stored at that slot, so that
  // payloads (photon powers) can be laid out beside the points. Empty when
  // the back end keeps the input order.
  virtual std::vector<uint32_t> order() const { return {}; }

  // Bytes this index allocated (its own copies of points included; the
  // caller's point array, when only referenced, not).
  virtual size_t memory_bytes() const = 0;

  virtual bool exact() const { return true; }
  // False when the library keeps its search state in process globals (ANN):
  // its searches then run one at a time under a mutex, and a measurement on
  // more than one thread is marked serialized.
  virtual bool concurrent() const { return true; }
  // The library measured, with its version ("nanoflann 1.4.3"), for the
  // sweep's environment columns; "pmlab" for a back end of our own.
  virtual std::string library() const { return "pmlab"; }
  virtual bool counts_nodes() const { return true; }
  virtual bool counts_distances() const { return true; }

  // The short name ("nanoflann") and the full spec with every build and
  // query parameter ("nanoflann:leaf=10").
  virtual std::string name() const = 0;
  virtual std::string spec() const = 0;
};

}  // namespace pmlab
