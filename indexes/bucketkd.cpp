// bucketkd: a kd-tree with buckets of points in its leaves, built for the
// photon gather. Leaves hold up to `leaf` points in blocks of eight x, eight
// y, eight z and eight rows (bucketkd_kernel.h), so a leaf is adjacent cache
// lines and its distances a few vector instructions (the kernel of the CPU's widest SIMD
// level, indexes/bucketkd_{scalar,avx2,avx512}.cpp); candidates are selected
// in a buffer, not a heap (indexes/bucketkd_search.h). The split is at the
// median of the cell's widest side; every leaf is full but the last of each
// subtree, so the slots hardly need padding. The top levels (subtrees of
// 65,536 points or more) split at the median of a sample instead, one pass
// each where an exact median costs about 1.5: those passes stream the whole
// array from memory, the rest run in cache.
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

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
  // Splits a[0..m), using spare[0..m) as the other half of a double buffer.
  std::unique_ptr<Top> split_top(Item* a, Item* spare, uint32_t m, const Box& box) const;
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
template <int A>
size_t partition_into(const Item* src, Item* dst, size_t m, float t) {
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
  if (m < 4 * kChunk || tbb::this_task_arena::max_concurrency() == 1)
    return scatter(0, m, 0, m - 1);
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

size_t partition_into(int axis, const Item* src, Item* dst, size_t m, float t) {
  if (axis == 0) return partition_into<0>(src, dst, m, t);
  if (axis == 1) return partition_into<1>(src, dst, m, t);
  return partition_into<2>(src, dst, m, t);
}

}  // namespace

std::unique_ptr<BucketKd::Top> BucketKd::split_top(Item* a, Item* spare, uint32_t m,
                                                   const Box& box) const {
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
  std::nth_element(sample, sample + kSample / 2, sample + kSample);
  float split = sample[kSample / 2];
  uint32_t left = uint32_t(partition_into(axis, a, spare, m, split));
  if (left < m / 4 || left > m - m / 4) {  // many equal coordinates: the exact median
    left = leaf_ * ((leaves_of(m) + 1) / 2);
    kd::select_axis(axis, spare, m, left);
    split = spare[left][axis];
  }
  t->axis = axis, t->split = split;
  Box lbox = box, rbox = box;
  lbox.hi[axis] = split, rbox.lo[axis] = split;
  // The items are in `spare` now: the children split them back into `a`.
  tbb::parallel_invoke([&] { t->left = split_top(spare, a, left, lbox); },
                       [&] { t->right = split_top(spare + left, a + left, m - left, rbox); });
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
  // The points as items and their box, in parallel: in fixed chunks, so
  // that the box is the same whatever the thread count (min and max are
  // exact anyway).
  constexpr size_t kChunk = size_t(1) << 16;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<Box> boxes(chunks);
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    Box& b = boxes[c];
    const size_t begin = c * kChunk, end = std::min(n, begin + kChunk);
    for (int a = 0; a < 3; ++a) b.lo[a] = b.hi[a] = pts[begin][a];
    for (size_t i = begin; i < end; ++i) {
      items[i] = Item{pts[i].x, pts[i].y, pts[i].z, bits_as_float(uint32_t(i))};
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = std::min(b.lo[a], items[i][a]);
        b.hi[a] = std::max(b.hi[a], items[i][a]);
      }
    }
  });
  Box box = boxes[0];
  for (const Box& b : boxes)
    for (int a = 0; a < 3; ++a)
      box.lo[a] = std::min(box.lo[a], b.lo[a]), box.hi[a] = std::max(box.hi[a], b.hi[a]);
  std::unique_ptr<Top> top = split_top(items.get(), spare.get(), uint32_t(n), box);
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

// The scratch of one thread's searches: 2k + a leaf's keys, and 8 more.
std::vector<uint64_t>& scratch_keys() {
  thread_local std::vector<uint64_t> keys;
  return keys;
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
  std::vector<uint64_t>& keys = scratch_keys();
  const uint32_t capacity = uint32_t(2 * k + bucketkd::kMaxLeaf);
  if (keys.size() < capacity + 8) keys.resize(capacity + 8);
  bucketkd::Candidates c{keys.data(), capacity, nullptr, nullptr};
  bucketkd::Counts counts;
  const float qa[3] = {q.x, q.y, q.z};
  const uint32_t found = knn_(view(), qa, uint32_t(k), r2max, c, counts);
  to_neighbors(keys.data(), found, out);
  stats.nodes_visited += counts.nodes, stats.distances += counts.points;
}

void BucketKd::radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
                      QueryStats& stats) const {
  stats.queries += 1;
  std::vector<uint64_t>& keys = scratch_keys();
  if (keys.size() < 1024) keys.resize(1024);
  auto grow = [](void* context, uint32_t* capacity) {
    auto& v = *static_cast<std::vector<uint64_t>*>(context);
    v.resize(2 * v.size());
    *capacity = uint32_t(v.size() - 8);
    return v.data();
  };
  bucketkd::Candidates c{keys.data(), uint32_t(keys.size() - 8), grow, &keys};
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

std::unique_ptr<PointIndex> make_bucketkd(SpecReader& params) {
  const int64_t leaf =
      params.integer("leaf", 32, "points a leaf holds at most: a multiple of 8 up to 64");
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
