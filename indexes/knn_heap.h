// The k best candidates of a k-nearest-neighbour search: a max-heap on squared
// distance whose top bounds the search once it holds k (Jensen's shrinking
// radius). Insertion is O(log k), which matters at k = 500.
#pragma once

#include <algorithm>
#include <vector>

#include "indexes/index.h"

namespace pmlab {

class KnnHeap {
 public:
  // Reuses `storage` (cleared) to avoid an allocation per query.
  KnnHeap(size_t k, float r2max, std::vector<Neighbor>& storage)
      : k_(k), bound_(r2max), items_(storage) {
    items_.clear();
    items_.reserve(k);
  }

  // The squared radius a candidate must not exceed.
  float bound() const { return bound_; }

  void push(uint32_t id, float dist2) {
    if (!(dist2 <= bound_) || k_ == 0) return;  // NaN never counts
    if (items_.size() < k_) {
      items_.push_back({id, dist2});
      std::push_heap(items_.begin(), items_.end(), closer);
      if (items_.size() == k_) bound_ = items_.front().dist2;
    } else {
      // Replace the farthest: pop it to the back, overwrite, push back in.
      std::pop_heap(items_.begin(), items_.end(), closer);
      items_.back() = {id, dist2};
      std::push_heap(items_.begin(), items_.end(), closer);
      bound_ = items_.front().dist2;
    }
  }

  size_t size() const { return items_.size(); }

 private:
  static bool closer(const Neighbor& a, const Neighbor& b) { return a.dist2 < b.dist2; }
  size_t k_;
  float bound_;
  std::vector<Neighbor>& items_;
};

}  // namespace pmlab
