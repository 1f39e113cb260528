// bucketkd: a kd-tree with buckets of points in its leaves, built for the
// photon gather. Leaves hold up to `leaf` points in blocks of eight x, eight
// y, eight z and eight rows (bucketkd_kernel.h), so a leaf is adjacent cache
// lines and its distances a few vector instructions (the kernel of the CPU's
// widest SIMD level, indexes/bucketkd_{scalar,avx2,avx512}.cpp); candidates are selected
// in a buffer, not a heap (indexes/bucketkd_search.h). The split is at the
// median of the cell's widest side; every leaf is full but the last of each
// subtree, so the slots hardly need padding. The top levels (subtrees of
// 65,536 points or more) split at medians of a sample instead, planned
// before the points are read and applied in two passes over them (count,
// then scatter), where a pass a level would stream the whole array from
// memory once a level: those passes are bandwidth, the rest run in cache.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/huge_pages.h"
#include "base/simd_level.h"
#include "base/usable_threads.h"
#include "indexes/bucketkd.h"
#include "indexes/bucketkd_kernel.h"
#include "indexes/index.h"
#include "indexes/kd_select.h"

namespace pmlab {

namespace {

using bucketkd::kLeaf;
using bucketkd::Node;
using kd::Item;

// Subtrees this large split at a sample's median; smaller ones exactly.
constexpr uint32_t kApproximate = 1 << 16;
// Subtrees this large are built as parallel tasks.
constexpr uint32_t kParallel = 1 << 14;

struct Box {
  float lo[3], hi[3];
};
struct TopPlan;

float bits_as_float(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

uint32_t round8(uint32_t m) {
  return (m + 7) / 8 * 8;
}

using KnnKernel = uint32_t (*)(const bucketkd::TreeView&, const float*, uint32_t, float,
                               bucketkd::Candidates&, bucketkd::Counts&);
using RadiusKernel = uint32_t (*)(const bucketkd::TreeView&, const float*, float,
                                  bucketkd::Candidates&, bucketkd::Counts&);

class BucketKd final : public PointIndex {
 public:
  BucketKd(uint32_t leaf, SimdLevel level) : leaf_(leaf), level_(level) {
    switch (level) {
      case SimdLevel::scalar:
        knn_ = bucketkd::knn_scalar, radius_ = bucketkd::radius_scalar;
        break;
      case SimdLevel::avx2:
        knn_ = bucketkd::knn_avx2, radius_ = bucketkd::radius_avx2;
        break;
      case SimdLevel::avx512:
        knn_ = bucketkd::knn_avx512, radius_ = bucketkd::radius_avx512;
        break;
    }
  }

  void build(const Vec3f* points, size_t n) override;
  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override;
  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override;
  std::vector<uint32_t> order() const override;
  size_t memory_bytes() const override {
    return nodes_count_ * sizeof(Node) + slots_ * 4 * sizeof(float);
  }
  std::string name() const override { return "bucketkd"; }
  std::string spec() const override {
    return "bucketkd:leaf=" + std::to_string(leaf_) + ",simd=" + simd_level_name(level_);
  }

 private:
  // A subtree split exactly: ceil(m / leaf) leaves, all full but the last.
  uint32_t leaves_of(uint32_t m) const { return (m + leaf_ - 1) / leaf_; }
  uint32_t nodes_of(uint32_t m) const { return 2 * leaves_of(m) - 1; }
  uint32_t slots_of(uint32_t m) const {
    const uint32_t full = leaves_of(m) - 1;
    return full * leaf_ + round8(m - full * leaf_);
  }

  // The top levels: split at sampled medians into subtrees below
  // kApproximate, whose place in the node and slot arrays is known only once
  // all are split.
  struct Top {
    int axis = -1;  // -1: a subtree split exactly
    float split = 0;
    std::unique_ptr<Top> left, right;
    Item* a = nullptr;
    uint32_t m = 0;
    Box box{};
    uint32_t right_node = 0;  // once laid out
  };
  struct Subtree {
    Item* a;
    uint32_t m;
    Box box;
    uint32_t node, slot;
  };
  // Splits a[0..m), using spare[0..m) as the other half of a double buffer;
  // partitions larger than parallel_above points run on several threads.
  std::unique_ptr<Top> split_top(Item* a, Item* spare, uint32_t m, const Box& box,
                                 size_t parallel_above) const;
  // The plan's node i at depth d over the items routed to its buckets.
  std::unique_ptr<Top> top_of_plan(const TopPlan& plan, size_t i, int d, const Box& box, Item* a,
                                   Item* spare, const std::vector<uint32_t>& first,
                                   size_t parallel_above) const;
  void lay_out(Top& t, uint32_t& node, uint32_t& slot, std::vector<Subtree>& subtrees,
               std::vector<std::pair<uint32_t, Top*>>& tops) const;
  void split_exact(Item* a, uint32_t m, Box box, uint32_t node, uint32_t slot);

  // Slot s's x; y, z and the row's bits follow kBlock floats apart.
  float* slot_fields(size_t s) const {
    return blocks_.get() + 4 * (s - s % bucketkd::kBlock) + s % bucketkd::kBlock;
  }
  bucketkd::TreeView view() const { return {blocks_.get(), nodes_.get(), n_}; }

  uint32_t leaf_;
  SimdLevel level_;
  KnnKernel knn_ = nullptr;
  RadiusKernel radius_ = nullptr;
  uint32_t n_ = 0;
  size_t nodes_count_ = 0, slots_ = 0;  // slots_: whole blocks, one spare
  AlignedBuffer<Node> nodes_;
  AlignedBuffer<float> blocks_;  // bucketkd_kernel.h: x[8] y[8] z[8] rows[8]
};

namespace {

// Moves src[0..m) into dst: the items whose coordinate `axis` is below t to
// the front in their order, the others to the back in reverse order, and
// returns how many are below. The arrangement is defined by the input
// alone, so the parallel pass (chunks counted, then scattered) gives what
// the serial one gives: the tree does not depend on the thread count.
// Counting first costs a pass; it pays only where a thread would otherwise
// idle, so the caller asks for it (`parallel`) only above a thread's share.
template <int A>
size_t partition_into(const Item* src, Item* dst, size_t m, float t, bool parallel) {
  // Returns where the front ended.
  auto scatter = [&](size_t begin, size_t end, size_t front, size_t back) {
    for (size_t i = begin; i < end; ++i) {
      const Item x = src[i];
      const bool below = x[A] < t;
      dst[below ? front : back] = x;
      front += below, back -= !below;
    }
    return front;
  };
  constexpr size_t kChunk = size_t(1) << 15;
  if (!parallel || m < 4 * kChunk) return scatter(0, m, 0, m - 1);
  const size_t chunks = (m + kChunk - 1) / kChunk;
  std::vector<size_t> below(chunks + 1, 0);
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    size_t count = 0;
    for (size_t i = c * kChunk; i < std::min(m, (c + 1) * kChunk); ++i) count += src[i][A] < t;
    below[c + 1] = count;
  });
  for (size_t c = 0; c < chunks; ++c) below[c + 1] += below[c];
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    const size_t begin = c * kChunk, above_before = begin - below[c];
    scatter(begin, std::min(m, begin + kChunk), below[c], m - 1 - above_before);
  });
  return below[chunks];
}

size_t partition_into(int axis, const Item* src, Item* dst, size_t m, float t, bool parallel) {
  if (axis == 0) return partition_into<0>(src, dst, m, t, parallel);
  if (axis == 1) return partition_into<1>(src, dst, m, t, parallel);
  return partition_into<2>(src, dst, m, t, parallel);
}

}  // namespace

// The top levels, planned on a sample of the points: a complete tree of
// `depth` levels in heap order (node i's children are 2i+1 and 2i+2) whose
// 2^depth leaves are buckets. Every point is routed to its bucket by
// `depth` comparisons, so all these levels cost two passes over the input.
struct TopPlan {
  int depth = 0;
  std::vector<int> axis;
  std::vector<float> split;

  // The buckets of p[0..m), m <= kRouteBatch, into out. Level by level, so
  // that the points' walks overlap: one walk is a chain of dependent loads.
  static constexpr size_t kRouteBatch = 256;
  static_assert(sizeof(Vec3f) == 3 * sizeof(float));
  void route(const Vec3f* p, size_t m, uint8_t* out) const {
    float c[kRouteBatch][3];
    uint32_t node[kRouteBatch];
    std::memcpy(c, p, m * sizeof(Vec3f));
    std::fill(node, node + m, 0);
    for (int d = 0; d < depth; ++d)
      for (size_t j = 0; j < m; ++j) {
        const uint32_t i = node[j];
        node[j] = 2 * i + 1 + !(c[j][axis[i]] < split[i]);
      }
    const uint32_t leaves = (uint32_t(1) << depth) - 1;
    for (size_t j = 0; j < m; ++j) out[j] = uint8_t(node[j] - leaves);
  }
};

// Buckets below kApproximate points on average, 256 at most (deeper levels
// then split one at a time). The deepest medians come from about 255 sample
// points each, as a split one at a time uses; the sample is at evenly spaced
// rows. Axes are the widest sides of the sample's cells. Depth 0 when the
// sample cannot be split (many equal coordinates): the caller falls back.
TopPlan plan_top(const Vec3f* pts, size_t n) {
  TopPlan plan;
  int depth = 0;
  while (depth < 8 && (n >> depth) >= kApproximate) ++depth;
  if (depth == 0) return plan;
  const size_t samples = size_t(255) << (depth - 1);
  std::vector<Item> sample(samples);
  Box box;
  for (int a = 0; a < 3; ++a) box.lo[a] = box.hi[a] = pts[0][a];
  // Each sample point is a cache miss (and mostly a TLB miss): read them on
  // every thread.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, samples, 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t j = r.begin(); j < r.end(); ++j) {
                        const Vec3f& p = pts[(uint64_t(2 * j + 1) * n) / (2 * samples)];
                        sample[j] = Item{p.x, p.y, p.z, 0};
                      }
                    });
  for (size_t j = 0; j < samples; ++j)
    for (int a = 0; a < 3; ++a)
      box.lo[a] = std::min(box.lo[a], sample[j][a]), box.hi[a] = std::max(box.hi[a], sample[j][a]);
  plan.axis.resize((size_t(1) << depth) - 1);
  plan.split.resize(plan.axis.size());
  bool ok = true;
  auto plan_node = [&](auto& self, size_t i, Item* s, size_t m, Box b, int d) -> void {
    if (d == depth || !ok) return;
    const int axis = kd::largest_axis(b.lo, b.hi);
    std::nth_element(s, s + m / 2, s + m, [axis](const Item& x, const Item& y) {
      return kd::nan_last_less(x[axis], y[axis]);
    });
    const float split = s[m / 2][axis];
    Item* mid = std::partition(s, s + m, [&](const Item& x) { return x[axis] < split; });
    const size_t left = size_t(mid - s);
    if (left < m / 4 || left > m - m / 4) ok = false;
    plan.axis[i] = axis, plan.split[i] = split;
    Box lbox = b, rbox = b;
    lbox.hi[axis] = split, rbox.lo[axis] = split;
    self(self, 2 * i + 1, s, left, lbox, d + 1);
    self(self, 2 * i + 2, mid, m - left, rbox, d + 1);
  };
  plan_node(plan_node, 0, sample.data(), samples, box, 0);
  if (ok) plan.depth = depth;
  return plan;
}

// Whether every split of the plan leaves between a quarter and three
// quarters of its points on each side, as a split one at a time ensures.
// first[b] is where bucket b begins.
bool balanced(const TopPlan& plan, const std::vector<uint32_t>& first) {
  for (int d = 0; d < plan.depth; ++d)
    for (size_t j = 0; j < (size_t(1) << d); ++j) {
      const size_t width = size_t(1) << (plan.depth - d);
      const uint32_t lo = first[j * width], mid = first[j * width + width / 2],
                     hi = first[(j + 1) * width];
      const uint32_t m = hi - lo, left = mid - lo;
      if (left < m / 4 || left > m - m / 4) return false;
    }
  return true;
}

std::unique_ptr<BucketKd::Top> BucketKd::split_top(Item* a, Item* spare, uint32_t m, const Box& box,
                                                   size_t parallel_above) const {
  auto t = std::make_unique<Top>();
  if (m < kApproximate) {
    t->a = a, t->m = m, t->box = box;
    return t;
  }
  const int axis = kd::largest_axis(box.lo, box.hi);
  // The median of 255 evenly spaced items: its rank is within a few percent
  // of the middle, and the subtrees below even the leaves out.
  constexpr int kSample = 255;
  float sample[kSample];
  for (int j = 0; j < kSample; ++j) sample[j] = a[(uint64_t(2 * j + 1) * m) / (2 * kSample)][axis];
  std::nth_element(sample, sample + kSample / 2, sample + kSample, kd::nan_last_less);
  float split = sample[kSample / 2];
  uint32_t left = uint32_t(partition_into(axis, a, spare, m, split, m > parallel_above));
  if (left < m / 4 || left > m - m / 4) {  // many equal coordinates: the exact median
    left = leaf_ * ((leaves_of(m) + 1) / 2);
    kd::select_axis(axis, spare, m, left);
    split = spare[left][axis];
  }
  t->axis = axis, t->split = split;
  Box lbox = box, rbox = box;
  lbox.hi[axis] = split, rbox.lo[axis] = split;
  // The items are in `spare` now: the children split them back into `a`.
  tbb::parallel_invoke(
      [&] { t->left = split_top(spare, a, left, lbox, parallel_above); },
      [&] { t->right = split_top(spare + left, a + left, m - left, rbox, parallel_above); });
  return t;
}

std::unique_ptr<BucketKd::Top> BucketKd::top_of_plan(const TopPlan& plan, size_t i, int d,
                                                     const Box& box, Item* a, Item* spare,
                                                     const std::vector<uint32_t>& first,
                                                     size_t parallel_above) const {
  if (d == plan.depth) {
    // A bucket holds kApproximate / 2 to kApproximate points on average
    // (plan_top), more where its depth is capped: one a little above is
    // still split exactly, in cache.
    const size_t b = i - ((size_t(1) << d) - 1);
    const uint32_t m = first[b + 1] - first[b];
    if (m >= 2 * kApproximate)
      return split_top(a + first[b], spare + first[b], m, box, parallel_above);
    auto t = std::make_unique<Top>();
    t->a = a + first[b], t->m = m, t->box = box;
    return t;
  }
  auto t = std::make_unique<Top>();
  t->axis = plan.axis[i], t->split = plan.split[i];
  Box lbox = box, rbox = box;
  lbox.hi[t->axis] = t->split, rbox.lo[t->axis] = t->split;
  t->left = top_of_plan(plan, 2 * i + 1, d + 1, lbox, a, spare, first, parallel_above);
  t->right = top_of_plan(plan, 2 * i + 2, d + 1, rbox, a, spare, first, parallel_above);
  return t;
}

void BucketKd::lay_out(Top& t, uint32_t& node, uint32_t& slot, std::vector<Subtree>& subtrees,
                       std::vector<std::pair<uint32_t, Top*>>& tops) const {
  if (t.axis < 0) {
    subtrees.push_back({t.a, t.m, t.box, node, slot});
    node += nodes_of(t.m), slot += slots_of(t.m);
    return;
  }
  const uint32_t self = node++;
  lay_out(*t.left, node, slot, subtrees, tops);
  t.right_node = node;
  tops.push_back({self, &t});
  lay_out(*t.right, node, slot, subtrees, tops);
}

void BucketKd::split_exact(Item* a, uint32_t m, Box box, uint32_t node, uint32_t slot) {
  if (m <= leaf_) {
    for (uint32_t j = 0; j < round8(m); ++j) {
      float* b = slot_fields(slot + j);
      const bool real = j < m;
      for (int f = 0; f < 4; ++f) b[f * bucketkd::kBlock] = real ? a[j][f] : 0;  // f 3: the row
    }
    nodes_[node] = {bits_as_float(slot), kLeaf | m << 2};
    return;
  }
  const uint32_t left = leaf_ * ((leaves_of(m) + 1) / 2);
  const int axis = kd::largest_axis(box.lo, box.hi);
  kd::select_axis(axis, a, m, left);
  const float split = a[left][axis];
  const uint32_t right = node + 1 + nodes_of(left);
  nodes_[node] = {split, uint32_t(axis) | right << 2};
  Box lbox = box;
  lbox.hi[axis] = split, box.lo[axis] = split;
  auto build_left = [&] { split_exact(a, left, lbox, node + 1, slot); };
  auto build_right = [&] { split_exact(a + left, m - left, box, right, slot + left); };
  if (m >= kParallel)
    tbb::parallel_invoke(build_left, build_right);
  else
    build_left(), build_right();
}

void BucketKd::build(const Vec3f* pts, size_t n) {
  if (n >= (size_t(1) << 31)) throw std::length_error("bucketkd: 2^31 points or more");
  if (n == 0) {
    n_ = 0, nodes_count_ = 0, slots_ = 0;
    return;
  }
  auto items = allocate_aligned<Item>(n), spare = allocate_aligned<Item>(n);
  const TopPlan plan = plan_top(pts, n);
  const size_t buckets = size_t(1) << plan.depth;
  // Pass 1 counts each chunk's points per bucket and takes its box; pass 2
  // moves them from the input into their buckets, in input order within
  // each. Fixed chunks: the arrangement is the same whatever the thread
  // count (and min and max are exact anyway).
  constexpr size_t kChunk = size_t(1) << 14;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<Box> boxes(chunks);
  // at[c * buckets + b]: chunk c's count in bucket b, then where its next
  // point there goes.
  std::vector<uint32_t> at(chunks * buckets, 0);
  // Each point's bucket, in `spare`'s bytes: unused until a fallback, and
  // in huge pages, where a buffer of its own would fault in 4 KiB at a time.
  uint8_t* bucket = reinterpret_cast<uint8_t*>(spare.get());
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    Box& b = boxes[c];
    uint32_t* count = &at[c * buckets];
    const size_t begin = c * kChunk, end = std::min(n, begin + kChunk);
    for (int a = 0; a < 3; ++a) b.lo[a] = b.hi[a] = pts[begin][a];
    for (size_t i = begin; i < end; ++i)
      for (int a = 0; a < 3; ++a)
        b.lo[a] = std::min(b.lo[a], pts[i][a]), b.hi[a] = std::max(b.hi[a], pts[i][a]);
    for (size_t i = begin; i < end; i += TopPlan::kRouteBatch)
      plan.route(pts + i, std::min(TopPlan::kRouteBatch, end - i), bucket + i);
    for (size_t i = begin; i < end; ++i) count[bucket[i]] += 1;
    // Fault in this chunk's share of `items` now: in the scatter every
    // thread writes everywhere, and its page faults would wait on each other.
    for (size_t i = begin; i < end; i += 4096 / sizeof(Item)) items[i] = Item{};
  });
  std::vector<uint32_t> first(buckets + 1, 0);
  for (size_t k = 0; k < buckets; ++k) {
    uint32_t next = first[k];
    for (size_t c = 0; c < chunks; ++c) {
      const uint32_t count = at[c * buckets + k];
      at[c * buckets + k] = next, next += count;
    }
    first[k + 1] = next;
  }
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    uint32_t* to = &at[c * buckets];
    for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
      items[to[bucket[i]]++] = Item{pts[i].x, pts[i].y, pts[i].z, bits_as_float(uint32_t(i))};
  });
  Box box = boxes[0];
  for (const Box& b : boxes)
    for (int a = 0; a < 3; ++a)
      box.lo[a] = std::min(box.lo[a], b.lo[a]), box.hi[a] = std::max(box.hi[a], b.hi[a]);
  // Below a thread's share of the points (with slack for the sampled
  // medians) the subtrees themselves keep every thread busy.
  const size_t threads = usable_threads();
  const size_t parallel_above = threads == 1 ? n : 3 * n / (2 * threads);
  // The plan's splits came from a sample: where one of them splits the
  // points themselves unevenly, the top is split one level at a time.
  std::unique_ptr<Top> top =
      plan.depth > 0 && balanced(plan, first)
          ? top_of_plan(plan, 0, 0, box, items.get(), spare.get(), first, parallel_above)
          : split_top(items.get(), spare.get(), uint32_t(n), box, parallel_above);
  std::vector<Subtree> subtrees;
  std::vector<std::pair<uint32_t, Top*>> tops;
  uint32_t nodes = 0, slots = 0;
  lay_out(*top, nodes, slots, subtrees, tops);

  // Allocate first: a bad_alloc must not leave a size that the arrays lack.
  const size_t padded = size_t(slots) + bucketkd::kBlock;  // a spare block the kernels may load
  auto node_array = allocate_aligned<Node>(nodes);
  auto blocks = allocate_aligned<float>(4 * padded);
  std::fill(blocks.get() + 4 * size_t(slots), blocks.get() + 4 * padded, 0.0f);
  nodes_ = std::move(node_array), blocks_ = std::move(blocks);
  nodes_count_ = nodes, slots_ = padded, n_ = uint32_t(n);
  for (const auto& [index, t] : tops)
    nodes_[index] = {t->split, uint32_t(t->axis) | t->right_node << 2};
  tbb::parallel_for(size_t(0), subtrees.size(), [&](size_t i) {
    const Subtree& s = subtrees[i];
    split_exact(s.a, s.m, s.box, s.node, s.slot);
  });
}

// The scratch of one thread's searches: the candidates' keys and the
// selection's spare (bucketkd_kernel.h says how much of each).
struct Scratch {
  std::vector<uint64_t> keys, spare;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

void to_neighbors(const uint64_t* keys, uint32_t found, std::vector<Neighbor>& out) {
  out.resize(found);
  for (uint32_t i = 0; i < found; ++i)
    out[i] = {uint32_t(keys[i]), bits_as_float(uint32_t(keys[i] >> 32))};
}

void BucketKd::knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
                   QueryStats& stats) const {
  stats.queries += 1;
  k = std::min<size_t>(k, n_);
  if (k == 0) return out.clear();
  Scratch& s = scratch();
  const uint32_t capacity = uint32_t(2 * k + bucketkd::kMaxLeaf);
  if (s.keys.size() < 2 * size_t(capacity) + 16) s.keys.resize(2 * size_t(capacity) + 16);
  if (s.spare.size() < 2 * size_t(capacity) + 16) s.spare.resize(2 * size_t(capacity) + 16);
  bucketkd::Candidates c{s.keys.data(), s.spare.data(), capacity, nullptr, nullptr};
  bucketkd::Counts counts;
  const float qa[3] = {q.x, q.y, q.z};
  const uint32_t found = knn_(view(), qa, uint32_t(k), r2max, c, counts);
  to_neighbors(s.keys.data(), found, out);
  stats.nodes_visited += counts.nodes, stats.distances += counts.points;
}

void BucketKd::radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
                      QueryStats& stats) const {
  stats.queries += 1;
  std::vector<uint64_t>& keys = scratch().keys;
  if (keys.size() < 1024) keys.resize(1024);
  auto grow = [](void* context, uint32_t* capacity) {
    auto& v = *static_cast<std::vector<uint64_t>*>(context);
    v.resize(2 * v.size());
    *capacity = uint32_t(v.size() - 8);
    return v.data();
  };
  bucketkd::Candidates c{keys.data(), nullptr, uint32_t(keys.size() - 8), grow, &keys};
  bucketkd::Counts counts;
  const float qa[3] = {q.x, q.y, q.z};
  const uint32_t found = radius_(view(), qa, r2max, c, counts);
  to_neighbors(keys.data(), found, out);
  stats.nodes_visited += counts.nodes, stats.distances += counts.points;
}

std::vector<uint32_t> BucketKd::order() const {
  std::vector<uint32_t> rows;
  rows.reserve(n_);
  for (size_t i = 0; i < nodes_count_; ++i) {
    const Node& node = nodes_[i];
    if ((node.meta & 3) != kLeaf) continue;
    uint32_t first;
    std::memcpy(&first, &node.split, sizeof first);
    for (uint32_t s = first; s < first + (node.meta >> 2); ++s) {
      uint32_t row;
      std::memcpy(&row, slot_fields(s) + 3 * bucketkd::kBlock, sizeof row);
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace

float bucketkd_select_only(const uint64_t* keys, uint32_t e, uint32_t k, SimdLevel level) {
  Scratch& s = scratch();
  const uint32_t capacity = 2 * k + bucketkd::kMaxLeaf;
  if (s.keys.size() < 2 * size_t(capacity) + 16) s.keys.resize(2 * size_t(capacity) + 16);
  if (s.spare.size() < 2 * size_t(capacity) + 16) s.spare.resize(2 * size_t(capacity) + 16);
  bucketkd::Candidates c{s.keys.data(), s.spare.data(), capacity, nullptr, nullptr};
  uint32_t kept = 0;
  switch (level) {
    case SimdLevel::scalar:
      kept = bucketkd::select_only_scalar(keys, e, k, kBucketKdLeaf, c);
      break;
    case SimdLevel::avx2:
      kept = bucketkd::select_only_avx2(keys, e, k, kBucketKdLeaf, c);
      break;
    case SimdLevel::avx512:
      kept = bucketkd::select_only_avx512(keys, e, k, kBucketKdLeaf, c);
      break;
  }
  uint64_t top = 0;
  for (uint32_t i = 0; i < kept; ++i) top = std::max(top, s.keys[i]);
  return bits_as_float(uint32_t(top >> 32));
}

std::unique_ptr<PointIndex> make_bucketkd(SpecReader& params) {
  const int64_t leaf = params.integer("leaf", kBucketKdLeaf,
                                      "points a leaf holds at most: a multiple of 8 up to 64");
  if (leaf < 8 || leaf > int64_t(bucketkd::kMaxLeaf) || leaf % 8 != 0)
    throw UsageError("bucketkd: leaf = " + std::to_string(leaf) +
                     " (a multiple of 8 from 8 to 64)");
  const std::string simd = params.string(
      "simd", "auto",
      "the kernel's instruction set: scalar, avx2, avx512, or auto (PMLAB_SIMD, else the "
      "widest this CPU has)");
  SimdLevel level;
  if (simd == "auto") {
    level = default_simd_level();
  } else {
    level = parse_simd_level(simd, "bucketkd: simd");
    const std::vector<SimdLevel> have = cpu_simd_levels();
    if (std::find(have.begin(), have.end(), level) == have.end()) {
      std::string names;
      for (SimdLevel l : have)
        names += (names.empty() ? "" : ", ") + std::string(simd_level_name(l));
      throw UsageError("bucketkd: simd = " + simd + ": this CPU lacks it (it has " + names + ")");
    }
  }
  return std::make_unique<BucketKd>(uint32_t(leaf), level);
}

}  // namespace pmlab
