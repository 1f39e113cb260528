#include "photon/map_assignment.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace pmlab {

std::vector<int> assign_maps(const std::vector<uint64_t>& photons, int ranks) {
  if (ranks < 1) throw std::invalid_argument("assign_maps: ranks must be at least 1");
  std::vector<uint32_t> order(photons.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return photons[a] > photons[b]; });
  std::vector<uint64_t> load(size_t(ranks), 0);
  std::vector<int> owner(photons.size(), 0);
  for (uint32_t m : order) {
    // min_element returns the first of equal loads: the lowest rank.
    const int r = int(std::min_element(load.begin(), load.end()) - load.begin());
    owner[m] = r;
    load[size_t(r)] += photons[m];
  }
  return owner;
}

std::vector<uint64_t> photons_per_rank(const std::vector<uint64_t>& photons,
                                       const std::vector<int>& owner, int ranks) {
  std::vector<uint64_t> load(size_t(ranks), 0);
  for (size_t m = 0; m < photons.size(); ++m) load.at(size_t(owner.at(m))) += photons[m];
  return load;
}

}  // namespace pmlab
