// Which rank owns each photon map of a distributed run (issue 18): the maps
// largest first (ties: the lower id), each to the rank that holds the fewest
// photons so far (ties: the lowest rank), the greedy LPT schedule. Every
// rank computes it from the same global counts, so all agree without a
// message.
#pragma once

#include <cstdint>
#include <vector>

namespace pmlab {

// owner[m] in [0, ranks) for every map; std::invalid_argument for ranks < 1.
std::vector<int> assign_maps(const std::vector<uint64_t>& photons_per_map, int ranks);

// Photons each rank owns under `owner`.
std::vector<uint64_t> photons_per_rank(const std::vector<uint64_t>& photons_per_map,
                                       const std::vector<int>& owner, int ranks);

}  // namespace pmlab
