// Disjoint sets over 0..n-1 (union-find) with path halving and union by
// size: near-constant amortised time per operation. The sets do not depend on
// the order of the unions; which element becomes a root does.
#pragma once

#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

namespace pmlab {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), uint32_t(0));
  }

  uint32_t find(uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];  // path halving
      x = parent_[x];
    }
    return x;
  }

  // True when a and b were in different sets.
  bool unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }

 private:
  std::vector<uint32_t> parent_;
  std::vector<uint32_t> size_;
};

}  // namespace pmlab
