// The embree back end: an Embree 3 BVH over the points and rtcPointQuery. The
// points are a user geometry, one primitive per point whose bounds are the
// point itself: Embree's point query skips RTC_GEOMETRY_TYPE_*_POINT (and
// curves) altogether, calling no callback for them. The query callback keeps
// the k best in a max-heap and shrinks the query radius as the k-th distance
// drops, so Embree culls the BVH with it. Exact: see search_radius().
//
// The index keeps its own copy of the points in Morton order, each beside its
// input row: the callback reads the point of every primitive it is given, and
// in input order those reads miss the cache (twice the query time at 1e6
// points). Ids are input rows all the same; order() gives the storage order.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "base/embree_device.h"
#include "base/error.h"
#include "base/morton.h"
#include "indexes/knn_heap.h"

namespace pmlab {

namespace {

const char* quality_name(RTCBuildQuality q) {
  return q == RTC_BUILD_QUALITY_LOW ? "low" : q == RTC_BUILD_QUALITY_HIGH ? "high" : "medium";
}

// Embree drops, silently, a primitive whose bounds reach FLT_LARGE (1.8e18) or
// are not finite. Such points are kept aside and scanned at every query.
bool embree_can_hold(const Vec3f& p) {
  const float limit = 1e18f;
  return std::fabs(p.x) < limit && std::fabs(p.y) < limit && std::fabs(p.z) < limit;
}

// The Euclidean query radius for squared bound b. Embree culls a box when its
// own float distance to it, squared, exceeds radius * radius; that distance
// may round (or fuse multiply-adds) differently from ours by a few ulps, so
// the radius is enlarged by 2^-19 relative (far more than those ulps) plus an
// absolute 1e-18 so that radius^2 never falls among the denormals. A box
// holding a point within b is then never culled; the extra candidates are
// rejected by our own comparison with b. sqrt(inf) = inf, which Embree takes.
float search_radius(float b) {
  return std::sqrt(b) * (1 + 0x1p-19f) + 1e-18f;
}

// A stored point and the input row it came from: one 16-byte read per callback.
struct Slot {
  Vec3f p;
  uint32_t row;
};

// The points Embree can hold, in Morton order over their bounding box.
std::vector<Slot> morton_sorted(std::vector<Slot> slots) {
  std::vector<Vec3f> points(slots.size());
  for (size_t i = 0; i < slots.size(); ++i) points[i] = slots[i].p;
  std::vector<Slot> sorted(slots.size());
  const std::vector<uint32_t> order = morton_order(points.data(), points.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = slots[order[i]];
  return sorted;
}

struct KnnSearch {
  const Slot* slots;
  Vec3f q;
  KnnHeap* heap;
  size_t k;
  uint64_t distances = 0;
};

bool knn_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<KnnSearch*>(args->userPtr);
  const Slot& slot = s->slots[args->primID];
  s->heap->push(slot.row, length_squared(slot.p - s->q));
  ++s->distances;
  if (s->heap->size() < s->k) return false;  // the bound is still r2max
  float r = search_radius(s->heap->bound());
  if (!(r < args->query->radius)) return false;
  args->query->radius = r;
  return true;  // tells Embree to cull with the smaller radius from now on
}

struct RadiusSearch {
  const Slot* slots;
  Vec3f q;
  float r2max;
  std::vector<Neighbor>* out;
  uint64_t distances = 0;
  std::exception_ptr error;  // push_back's bad_alloc, rethrown once Embree returns
};

bool radius_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<RadiusSearch*>(args->userPtr);
  if (s->error) return false;
  const Slot& slot = s->slots[args->primID];
  float d2 = length_squared(slot.p - s->q);
  ++s->distances;
  if (!(d2 <= s->r2max)) return false;
  try {
    s->out->push_back({slot.row, d2});
  } catch (...) {
    // An exception must not unwind through Embree: stop the search instead.
    s->error = std::current_exception();
    args->query->radius = 0;
    return true;
  }
  return false;
}

void point_bounds(const RTCBoundsFunctionArguments* args) {
  const Vec3f& p = static_cast<const Slot*>(args->geometryUserPtr)[args->primID].p;
  RTCBounds* b = args->bounds_o;
  b->lower_x = b->upper_x = p.x;
  b->lower_y = b->upper_y = p.y;
  b->lower_z = b->upper_z = p.z;
}

// Called from Embree's build threads: bytes > 0 allocated, < 0 freed.
bool on_memory(void* user, ssize_t bytes, bool) {
  static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes), std::memory_order_relaxed);
  return true;
}

// One Embree device for every index. A process can make only about a
// thousand devices (error 1 after 1022 here), and topology mode on a finely
// split scene needs an index per map (the built-in terrain at alpha 30: over
// 2,000 maps). The device's memory monitor then counts for every index, so
// the Embree calls of builds and releases take turns under the mutex (Embree
// still builds each BVH in parallel) and an index's bytes are the monitor's
// change over its own build. The device lives while some index does.
struct SharedDevice {
  std::mutex mutex;
  RTCDevice device = nullptr;
  size_t users = 0;
  std::string error;                   // set by Embree's error callback
  std::atomic<int64_t> live_bytes{0};  // kept by Embree's memory monitor callback
};

SharedDevice& shared_device() {
  static SharedDevice shared;
  return shared;
}

// Runs f holding the shared device's mutex, isolated: while Embree's build
// waits for its TBB tasks, this thread must not pick up a task of an
// enclosing parallel loop (another map's build) that would wait for the
// mutex it holds.
template <typename F>
void with_shared_device(const F& f) {
  SharedDevice& shared = shared_device();
  std::lock_guard<std::mutex> lock(shared.mutex);
  tbb::this_task_arena::isolate(f);
}

class EmbreeIndex final : public PointIndex {
 public:
  explicit EmbreeIndex(RTCBuildQuality quality) : quality_(quality) {
    with_shared_device([&] {
      SharedDevice& shared = shared_device();
      if (!shared.device) {
        shared.device = new_embree_device(shared.error);
        rtcSetDeviceMemoryMonitorFunction(shared.device, on_memory, &shared.live_bytes);
      }
      ++shared.users;
      device_ = shared.device;
    });
  }

  ~EmbreeIndex() override {
    with_shared_device([&] {
      SharedDevice& shared = shared_device();
      if (scene_) rtcReleaseScene(scene_);
      if (--shared.users == 0) {
        rtcReleaseDevice(shared.device);
        shared.device = nullptr;
      }
    });
  }

  EmbreeIndex(const EmbreeIndex&) = delete;
  EmbreeIndex& operator=(const EmbreeIndex&) = delete;

  void build(const Vec3f* points, size_t n) override {
    with_shared_device([&] {
      if (scene_) rtcReleaseScene(scene_), scene_ = nullptr;
    });
    n_ = 0;
    live_bytes_ = 0;
    slots_.clear(), strays_.clear();
    if (n > std::numeric_limits<uint32_t>::max())
      throw std::runtime_error("embree: more than 2^32 - 1 points");
    std::vector<Slot> held;
    held.reserve(n);
    for (size_t i = 0; i < n; ++i)
      (embree_can_hold(points[i]) ? held : strays_).push_back({points[i], uint32_t(i)});
    slots_ = morton_sorted(std::move(held));
    strays_.shrink_to_fit();

    with_shared_device([&] {
      const std::atomic<int64_t>& live = shared_device().live_bytes;
      const int64_t before = live.load();
      struct Count {  // also when check() throws: what the failed build left
        const std::atomic<int64_t>& live;
        int64_t before;
        int64_t& out;
        ~Count() { out = live.load() - before; }
      } count{live, before, live_bytes_};
      scene_ = rtcNewScene(device_);
      check("creating the scene");
      rtcSetSceneBuildQuality(scene_, quality_);
      if (!slots_.empty()) {
        RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
        check("creating the user geometry");
        rtcSetGeometryUserPrimitiveCount(geometry, unsigned(slots_.size()));
        rtcSetGeometryUserData(geometry, slots_.data());
        rtcSetGeometryBoundsFunction(geometry, point_bounds, slots_.data());
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(scene_, geometry);
        rtcReleaseGeometry(geometry);
        check("creating the point geometry");
      }
      rtcCommitScene(scene_);
      check("building the BVH");
    });
    n_ = n;
  }

  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override {
    stats.queries += 1;
    k = std::min(k, n_);  // k beyond n changes nothing but the heap's reservation
    KnnHeap heap(k, r2max, out);
    if (k == 0 || !(r2max >= 0)) return;
    for (const Slot& s : strays_) heap.push(s.row, length_squared(s.p - q));
    stats.distances += strays_.size();
    if (!isfinite(q)) {  // Embree's traversal is undefined there: every distance
      for (const Slot& s : slots_) heap.push(s.row, length_squared(s.p - q));
      stats.distances += slots_.size();
      return;
    }
    if (slots_.empty()) return;  // every point a stray: the scene is empty
    KnnSearch search{slots_.data(), q, &heap, k, 0};
    // Embree 3 culls BVH nodes against this starting radius throughout and
    // against the shrunk one only when it pops a node from its stack, so a
    // finite r2max prunes more than the shrinking does.
    run(q, search_radius(heap.size() < k ? r2max : heap.bound()), knn_callback, &search);
    stats.distances += search.distances;
  }

  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override {
    out.clear();
    stats.queries += 1;
    if (n_ == 0 || !(r2max >= 0)) return;
    auto consider = [&](const Slot& s) {
      float d2 = length_squared(s.p - q);
      if (d2 <= r2max) out.push_back({s.row, d2});
    };
    for (const Slot& s : strays_) consider(s);
    stats.distances += strays_.size();
    if (!isfinite(q)) {
      for (const Slot& s : slots_) consider(s);
      stats.distances += slots_.size();
      return;
    }
    if (slots_.empty()) return;
    RadiusSearch search{slots_.data(), q, r2max, &out, 0, nullptr};
    run(q, search_radius(r2max), radius_callback, &search);
    stats.distances += search.distances;
    if (search.error) std::rethrow_exception(search.error);
  }

  std::vector<uint32_t> order() const override {
    std::vector<uint32_t> rows;
    rows.reserve(slots_.size() + strays_.size());
    for (const Slot& s : slots_) rows.push_back(s.row);
    for (const Slot& s : strays_) rows.push_back(s.row);
    return rows;
  }

  size_t memory_bytes() const override {
    // What Embree's memory monitor reported over this index's build, net of
    // frees (BVH nodes, leaves, geometry), plus our copy of the points.
    return size_t(std::max<int64_t>(live_bytes_, 0)) +
           (slots_.capacity() + strays_.capacity()) * sizeof(Slot);
  }
  bool counts_nodes() const override { return false; }  // Embree does not report them
  std::string name() const override { return "embree"; }
  std::string library() const override { return "Embree " RTC_VERSION_STRING; }
  std::string spec() const override {
    return std::string("embree:quality=") + quality_name(quality_);
  }

 private:
  void run(const Vec3f& q, float radius, RTCPointQueryFunction callback, void* user) const {
    RTCPointQuery query;
    query.x = q.x, query.y = q.y, query.z = q.z;
    query.time = 0;
    query.radius = radius;
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(scene_, &query, &context, callback, user);
  }

  // Holding the shared device's mutex.
  void check(const char* what) {
    std::string& error = shared_device().error;
    RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE && error.empty()) return;
    std::string message =
        error.empty() ? "Embree error " + std::to_string(int(code)) : std::move(error);
    error.clear();
    if (scene_) rtcReleaseScene(scene_), scene_ = nullptr;
    n_ = 0;  // the index answers as if empty until the next build
    slots_.clear(), strays_.clear();
    throw std::runtime_error(message + " (" + what + ")");
  }

  RTCBuildQuality quality_;
  RTCDevice device_ = nullptr;  // the shared one
  RTCScene scene_ = nullptr;
  int64_t live_bytes_ = 0;  // the memory monitor's change over the last build
  size_t n_ = 0;
  std::vector<Slot> slots_;   // primitive i of the user geometry is slots_[i]
  std::vector<Slot> strays_;  // the points Embree cannot hold (see embree_can_hold)
};

}  // namespace

std::unique_ptr<PointIndex> make_embree_points(SpecReader& params) {
  std::string q = params.string("quality", "medium", "BVH build quality: low, medium or high");
  RTCBuildQuality quality;
  if (q == "low") {
    quality = RTC_BUILD_QUALITY_LOW;
  } else if (q == "medium") {
    quality = RTC_BUILD_QUALITY_MEDIUM;
  } else if (q == "high") {
    quality = RTC_BUILD_QUALITY_HIGH;
  } else {
    throw UsageError("index 'embree': quality = '" + q + "' is not low, medium or high");
  }
  return std::make_unique<EmbreeIndex>(quality);
}

}  // namespace pmlab
