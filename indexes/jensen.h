// Jensen's left-balanced kd-tree (Realistic Image Synthesis Using Photon
// Mapping, 2001, and its photonmap.cc) stored as an implicit heap: slot i has
// children 2i+1 and 2i+2 (0-based), every slot 0..n-1 holds a photon, and no
// pointers are stored. The photon record is a parameter so the cache study
// can compare layouts; the split axis lives in the record where it has room,
// else in a side array of one byte per internal node.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <tbb/parallel_invoke.h>

#include "base/huge_pages.h"
#include "indexes/index.h"
#include "indexes/kd_select.h"
#include "indexes/photon_records.h"

namespace pmlab {

namespace jensen_detail {

using kd::Item;
using kd::item_id;
using kd::largest_axis;
using kd::select;

// The size of the left subtree of a left-balanced (complete) tree of m nodes:
// photonmap.cc's median computation, relative to the segment's start.
inline uint32_t left_size(uint32_t m) {
  uint32_t median = 1;
  while (4 * median <= m) median += median;
  return 3 * median <= m ? 2 * median - 1 : m - median;
}

inline float dist2(const float a[3], const float b[3]) {
  float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// The k best, kept as Jensen does: an unordered array until k are found,
// then a max-heap on dist2 whose top is the search radius. ids are slots.
// The storage holds k + 1 items: items[k] is a sentinel (-inf) that spares
// the heap a bounds test.
class KnnSink {
 public:
  KnnSink(size_t k, float r2max, Neighbor* items) : items_(items), k_(k), bound_(r2max) {
    items_[k] = {0, -std::numeric_limits<float>::infinity()};
  }
  float bound() const { return bound_; }
  size_t size() const { return found_; }
  void add(uint32_t slot, float d2) {
    if (!(d2 <= bound_)) return;  // NaN never counts
    if (found_ < k_) {
      items_[found_++] = {slot, d2};
      if (found_ < k_) return;
      std::make_heap(items_, items_ + k_,
                     [](const Neighbor& x, const Neighbor& y) { return x.dist2 < y.dist2; });
    } else {
      replace_top({slot, d2});
    }
    bound_ = items_[0].dist2;
  }

 private:
  // Floyd's: the hole sinks along the larger children to the bottom, then
  // the new item rises; new items mostly belong near the bottom.
  void replace_top(Neighbor x) {
    size_t hole = 0, c;
    while ((c = 2 * hole + 1) < k_) {
      c += items_[c + 1].dist2 > items_[c].dist2;
      items_[hole] = items_[c];
      hole = c;
    }
    while (hole > 0) {
      size_t parent = (hole - 1) / 2;
      if (items_[parent].dist2 >= x.dist2) break;
      items_[hole] = items_[parent];
      hole = parent;
    }
    items_[hole] = x;
  }
  Neighbor* items_;
  size_t k_, found_ = 0;
  float bound_;
};

class RadiusSink {
 public:
  RadiusSink(float r2max, std::vector<Neighbor>& out) : out_(out), bound_(r2max) { out.clear(); }
  float bound() const { return bound_; }
  void add(uint32_t slot, float d2) {
    if (d2 <= bound_) out_.push_back({slot, d2});
  }

 private:
  std::vector<Neighbor>& out_;
  float bound_;
};

// What the search reads, hoisted into locals (the sink's stores could
// otherwise alias the tree's members and force reloads). AoS: one record per
// slot, the axis in it or in a side array.
template <class Record>
struct AosView {
  const Record* rec;
  const uint8_t* axes;
  float coord(size_t slot, int a) const { return rec[slot].pos[a]; }
  float dist2(const float q[3], size_t slot) const {
    return jensen_detail::dist2(q, rec[slot].pos);
  }
  int axis(size_t slot) const {
    if constexpr (Record::kAxisInRecord)
      return rec[slot].axis;
    else
      return axes[slot];
  }
  // The lines of the 16 contiguous slots first..first+15.
  void prefetch16(size_t first) const {
    constexpr int kLines = int((16 * sizeof(Record) + 63) / 64) + 1;
    uintptr_t line = reinterpret_cast<uintptr_t>(rec + first) & ~uintptr_t(63);
    for (int l = 0; l < kLines; ++l)
      __builtin_prefetch(reinterpret_cast<const void*>(line + 64 * l));
  }
};

// SoA: x[], y[], z[] by slot, `stride` floats apart in one block (so that
// a coordinate is one load at x + a * stride + slot). Each array starts one
// float into a 64-byte line, so the 16 slots four levels below slot i
// (16i+15..16i+30) fill one line of each array.
struct SoaView {
  const float* x;
  size_t stride;
  const uint8_t* axes;
  float coord(size_t slot, int a) const { return x[size_t(a) * stride + slot]; }
  float dist2(const float q[3], size_t slot) const {
    float dx = q[0] - x[slot], dy = q[1] - x[stride + slot], dz = q[2] - x[2 * stride + slot];
    return dx * dx + dy * dy + dz * dz;
  }
  int axis(size_t slot) const { return axes[slot]; }
  void prefetch16(size_t first) const {  // first % 16 == 15: one line each
    for (int a = 0; a < 3; ++a) __builtin_prefetch(x + size_t(a) * stride + first);
  }
};

}  // namespace jensen_detail

template <class Record>
class JensenTree {
 public:
  // PositionsSoA (photon_records.h): three coordinate arrays, no records.
  static constexpr bool kSoA = std::is_same_v<Record, PositionsSoA>;
  static constexpr bool kAxisInRecord = Record::kAxisInRecord;

  // Builds over pts[0..n-1] (n < 2^32). Records get the positions and the
  // split axes; their other fields are zero, to be filled by slot:
  // records()[slot] belongs to input row order()[slot].
  void build(const Vec3f* pts, size_t n);

  size_t size() const { return n_; }
  // The records, by slot (none with PositionsSoA).
  Record* records() { return records_.get(); }
  const Record* records() const { return records_.get(); }
  const uint32_t* order() const { return order_.get(); }
  // The split axis of an internal node (slot < size() / 2).
  int axis(size_t slot) const { return view().axis(slot); }
  // The stored position's coordinate a, and the position.
  float coord(size_t slot, int a) const { return view().coord(slot, a); }
  Vec3f position(size_t slot) const { return {coord(slot, 0), coord(slot, 1), coord(slot, 2)}; }

  // The min(k, n) nearest within squared radius r2max, unordered; ids are slots.
  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const;
  // Every point within squared radius r2max; ids are slots.
  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out, QueryStats& stats) const;

  size_t memory_bytes() const {
    if constexpr (kSoA)
      return 3 * stride_ * sizeof(float) + n_ * sizeof(uint32_t) + n_ / 2;
    else
      return n_ * (sizeof(Record) + sizeof(uint32_t)) + (kAxisInRecord ? 0 : n_ / 2);
  }

 private:
  using Item = jensen_detail::Item;
  using View = std::conditional_t<kSoA, jensen_detail::SoaView, jensen_detail::AosView<Record>>;
  struct Box {
    float lo[3], hi[3];
  };
  // Subtrees of at least this many points are balanced in parallel: large
  // enough that a task's overhead (about a microsecond) is noise.
  static constexpr uint32_t kParallelBalance = 1 << 15;
  View view() const {
    if constexpr (kSoA)
      return {soa_.get() + 1, stride_, axes_.get()};
    else
      return {records_.get(), axes_.get()};
  }
  void balance(Item* a, uint32_t m, uint32_t slot, Box box);
  void place(uint32_t slot, const Item& item, int axis);
  template <class Sink>
  void search(const Vec3f& q, Sink& sink, QueryStats& stats) const;

  uint32_t n_ = 0;
  AlignedBuffer<Record> records_;  // AoS
  AlignedBuffer<float> soa_;       // SoA: x, y, z, stride_ floats each (a padding float first)
  size_t stride_ = 0;
  AlignedBuffer<uint8_t> axes_;  // slots < n/2, when the record has no room
  AlignedBuffer<uint32_t> order_;
};

template <class Record>
void JensenTree<Record>::build(const Vec3f* pts, size_t n) {
  if (n > std::numeric_limits<uint32_t>::max()) throw std::length_error("jensen: over 2^32 points");
  // Allocate first: a bad_alloc must not leave a size that the arrays lack.
  AlignedBuffer<Record> records;
  AlignedBuffer<float> soa;
  // Each coordinate array: one float of padding, then n, rounded up to whole
  // lines, so that every array starts one float into a line.
  const size_t stride = (n + 1 + 15) / 16 * 16;
  if constexpr (kSoA)
    soa = allocate_aligned<float>(3 * stride);
  else
    records = allocate_aligned<Record>(n);
  auto order = allocate_aligned<uint32_t>(n);
  AlignedBuffer<uint8_t> axes;
  if constexpr (!kAxisInRecord) axes = allocate_aligned<uint8_t>(n / 2);
  records_ = std::move(records), soa_ = std::move(soa), order_ = std::move(order),
  axes_ = std::move(axes);
  stride_ = kSoA ? stride : 0;
  n_ = uint32_t(n);
  if (n == 0) return;
  auto items = allocate_aligned<Item>(n);
  Box box;
  for (int a = 0; a < 3; ++a) box.lo[a] = box.hi[a] = pts[0][a];
  for (size_t i = 0; i < n; ++i) {
    uint32_t id = uint32_t(i);
    float id_bits;
    std::memcpy(&id_bits, &id, sizeof id);
    items[i] = Item{pts[i].x, pts[i].y, pts[i].z, id_bits};
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min(box.lo[a], items[i][a]);
      box.hi[a] = std::max(box.hi[a], items[i][a]);
    }
  }
  balance(items.get(), n_, 0, box);
}

template <class Record>
void JensenTree<Record>::place(uint32_t slot, const Item& item, int axis) {
  if constexpr (kSoA) {
    float* x = soa_.get() + 1;
    x[slot] = item[0], x[stride_ + slot] = item[1], x[2 * stride_ + slot] = item[2];
  } else {
    // Written in place: a record assembled on the stack is copied with wide
    // loads over its narrow field stores, which stall (builds 3-6% slower).
    Record& r = records_[slot];
    r = Record{};
    r.pos[0] = item[0], r.pos[1] = item[1], r.pos[2] = item[2];
    if constexpr (kAxisInRecord) r.axis = uint8_t(axis);
  }
  if constexpr (!kAxisInRecord)
    if (slot < n_ / 2) axes_[slot] = uint8_t(axis);
  order_[slot] = jensen_detail::item_id(item);
}
template <class Record>
void JensenTree<Record>::balance(Item* a, uint32_t m, uint32_t slot, Box box) {
  if (m == 1) return place(slot, a[0], 0);
  uint32_t left = jensen_detail::left_size(m);
  int axis = jensen_detail::largest_axis(box.lo, box.hi);
  switch (axis) {
    case 0:
      jensen_detail::select<0>(a, 0, 0, m - 1, left);
      break;
    case 1:
      jensen_detail::select<1>(a, 0, 0, m - 1, left);
      break;
    default:
      jensen_detail::select<2>(a, 0, 0, m - 1, left);
  }
  place(slot, a[left], axis);
  float split = a[left][axis];
  Box lbox = box;
  lbox.hi[axis] = split;
  box.lo[axis] = split;
  auto build_left = [&] { balance(a, left, 2 * slot + 1, lbox); };
  auto build_right = [&] {
    if (m - left > 1) balance(a + left + 1, m - left - 1, 2 * slot + 2, box);
  };
  // The subtrees are independent: large ones are built in parallel, so that
  // one map holding most photons does not leave the other cores idle. The
  // tree is the same whatever the thread count.
  if (m >= kParallelBalance) {
    tbb::parallel_invoke(build_left, build_right);
  } else {
    build_left();
    build_right();
  }
}

template <class Record>
template <class Sink>
void JensenTree<Record>::search(const Vec3f& qv, Sink& sink, QueryStats& stats) const {
  stats.queries += 1;
  const size_t n = n_;
  if (n == 0) return;
  const float q[3] = {qv.x, qv.y, qv.z};
  const View v = view();
  // A node's own point is at least as far as its split plane, so it waits
  // with the far subtree, behind the near one (Jensen checks it last too).
  struct Pending {
    uint32_t far;  // the far child (maybe n: none); its parent's point waits too
    float d2;      // squared distance to the parent's split plane
  };
  Pending stack[64];  // one per level of descent: 32 at most
  int top = 0;
  uint64_t visited = 0, distances = 0;
  size_t i = 0;
  for (;;) {
    ++visited;
    if (2 * i + 1 < n) {  // internal; photonmap.cc's `i < n/2 - 1` skips the last ones
      // The 16 descendants four levels down are contiguous: fetching them now
      // overlaps the cache misses of the next steps (-30% at 1e6 points).
      if (16 * i + 15 < n) v.prefetch16(16 * i + 15);
      int a = v.axis(i);
      float d = q[a] - v.coord(i, a);
      size_t near = 2 * i + 1 + (d > 0), far = 2 * i + 2 - (d > 0);
      if (d * d <= sink.bound()) stack[top++] = {uint32_t(far), d * d};
      if (near < n) {
        i = near;
        continue;
      }
    } else {
      ++distances;
      sink.add(uint32_t(i), v.dist2(q, i));
    }
    for (;;) {  // the next pending far side still within the bound
      if (top == 0) {
        stats.nodes_visited += visited;
        stats.distances += distances;
        return;
      }
      Pending p = stack[--top];
      if (p.d2 > sink.bound()) continue;
      size_t parent = (p.far - 1) / 2;
      ++distances;
      sink.add(uint32_t(parent), v.dist2(q, parent));
      if (p.far < n) {
        i = p.far;
        break;
      }
    }
  }
}

template <class Record>
void JensenTree<Record>::knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
                             QueryStats& stats) const {
  k = std::min<size_t>(k, n_);
  out.resize(k + 1);
  jensen_detail::KnnSink sink(k, r2max, out.data());
  if (k > 0)
    search(q, sink, stats);
  else
    stats.queries += 1;
  out.resize(sink.size());
}

template <class Record>
void JensenTree<Record>::radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
                                QueryStats& stats) const {
  jensen_detail::RadiusSink sink(r2max, out);
  search(q, sink, stats);
}

}  // namespace pmlab
