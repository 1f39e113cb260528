#include "photon/photon_exchange.h"

#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "base/error.h"

namespace pmlab {

namespace {

// A photon on the wire, with its global index (44 bytes, no padding).
struct Sent {
  Photon photon;
  uint32_t index;
};
static_assert(sizeof(Sent) == sizeof(Photon) + sizeof(uint32_t));

}  // namespace

OwnedPhotons exchange_photons(Comm& comm, const TracedShare& share,
                              const std::vector<int32_t>& map_of_polygon,
                              const std::vector<int>& owner) {
  if (share.stats.stored > std::numeric_limits<uint32_t>::max())
    throw InputError("distributed maps hold at most 2^32 photons, the run stored " +
                     std::to_string(share.stats.stored));
  const size_t ranks = size_t(comm.size());
  auto owner_of = [&](const Photon& p) {
    const int32_t m = p.polygon < map_of_polygon.size() ? map_of_polygon[p.polygon] : -1;
    if (m < 0) throw std::logic_error("exchange_photons: a photon on a polygon without a map");
    return size_t(owner[size_t(m)]);
  };
  std::vector<size_t> count(ranks, 0);
  for (const Photon& p : share.photons) ++count[owner_of(p)];
  std::vector<Bytes> out(ranks);
  std::vector<Sent*> next(ranks);
  for (size_t r = 0; r < ranks; ++r) {
    out[r].resize(count[r] * sizeof(Sent));
    next[r] = reinterpret_cast<Sent*>(out[r].data());
  }
  for (const PhotonChunk& c : share.chunks)
    for (size_t j = 0; j < c.count; ++j) {
      const Photon& p = share.photons[c.begin + j];
      Sent s{p, uint32_t(c.first + j)};
      std::memcpy(next[owner_of(p)]++, &s, sizeof s);
    }
  std::vector<Bytes> in = comm.all_to_all(std::move(out));

  // The N sorted streams merged by index (N is small: a linear minimum).
  OwnedPhotons owned;
  size_t total = 0;
  for (const Bytes& b : in) total += b.size() / sizeof(Sent);
  owned.photons.reserve(total), owned.tracer_index.reserve(total);
  owned.received = total - in[size_t(comm.rank())].size() / sizeof(Sent);
  std::vector<size_t> at(ranks, 0);
  auto sent = [&](size_t r, size_t i) {
    Sent s;
    std::memcpy(&s, in[r].data() + i * sizeof(Sent), sizeof s);
    return s;
  };
  for (size_t k = 0; k < total; ++k) {
    size_t best = ranks;
    uint32_t best_index = 0;
    for (size_t r = 0; r < ranks; ++r) {
      if (at[r] * sizeof(Sent) >= in[r].size()) continue;
      const uint32_t i = sent(r, at[r]).index;
      if (best == ranks || i < best_index) best = r, best_index = i;
    }
    const Sent s = sent(best, at[best]++);
    owned.photons.push_back(s.photon);
    owned.tracer_index.push_back(s.index);
  }
  return owned;
}

TracedShare share_of(const Comm& comm, const TraceResult& all) {
  const size_t n = all.photons.size(), r = size_t(comm.rank()), N = size_t(comm.size());
  const size_t begin = r * n / N, end = (r + 1) * n / N;
  TracedShare share;
  share.photons.assign(all.photons.begin() + long(begin), all.photons.begin() + long(end));
  share.chunks.push_back({begin, 0, end - begin});
  share.stats = all.stats;
  share.local = all.stats;
  share.local.stored = end - begin;
  return share;
}

}  // namespace pmlab
