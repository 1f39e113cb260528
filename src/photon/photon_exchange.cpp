#include "photon/photon_exchange.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "base/error.h"
#include "base/huge_pages.h"

namespace pmlab {

namespace {

// A photon on the wire, with its global index (44 bytes, no padding).
struct Sent {
  Photon photon;
  uint32_t index;
};
static_assert(sizeof(Sent) == sizeof(Photon) + sizeof(uint32_t));

}  // namespace

OwnedPhotons exchange_photons(Comm& comm, TracedShare share,
                              const std::vector<int32_t>& map_of_polygon,
                              const std::vector<int>& owner) {
  if (share.stats.stored > std::numeric_limits<uint32_t>::max())
    throw InputError("distributed maps hold at most 2^32 photons, the run stored " +
                     std::to_string(share.stats.stored));
  const size_t ranks = size_t(comm.size()), self = size_t(comm.rank());
  // One rank whose chunks lie at their global indices holds the one-process list.
  bool in_place = ranks == 1;
  size_t held = 0;
  for (const PhotonChunk& c : share.chunks) {
    in_place = in_place && c.first == c.begin && c.begin == held;
    held += c.count;
  }
  if (in_place && held == share.photons.size()) {
    OwnedPhotons owned;
    owned.photons = std::move(share.photons);  // the one-process list: no copy, no index
    return owned;
  }
  auto owner_of = [&](const Photon& p) {
    const int32_t m = p.polygon < map_of_polygon.size() ? map_of_polygon[p.polygon] : -1;
    if (m < 0) throw std::logic_error("exchange_photons: a photon on a polygon without a map");
    return size_t(owner[size_t(m)]);
  };
  // The photons this rank keeps do not travel: their rows in the share and
  // their indices. Where a 4 KiB page fault costs microseconds, every
  // buffer touched costs time (base/huge_pages.h): the big ones get huge pages.
  std::vector<size_t> count(ranks, 0);
  for (const PhotonChunk& c : share.chunks)
    for (size_t j = 0; j < c.count; ++j) ++count[owner_of(share.photons[c.begin + j])];
  std::vector<Bytes> out(ranks);
  std::vector<unsigned char*> next(ranks);
  for (size_t r = 0; r < ranks; ++r) {
    if (r == self) continue;
    out[r].reserve(count[r] * sizeof(Sent));
    advise_huge_pages(out[r].data(), out[r].capacity());
    out[r].resize(count[r] * sizeof(Sent));
    next[r] = out[r].data();
  }
  std::vector<uint32_t> kept_row, kept_index;
  kept_row.reserve(count[self]), kept_index.reserve(count[self]);
  for (const PhotonChunk& c : share.chunks)
    for (size_t j = 0; j < c.count; ++j) {
      const Photon& p = share.photons[c.begin + j];
      const size_t to = owner_of(p);
      if (to == self) {
        kept_row.push_back(uint32_t(c.begin + j));
        kept_index.push_back(uint32_t(c.first + j));
        continue;
      }
      const Sent s{p, uint32_t(c.first + j)};
      std::memcpy(next[to], &s, sizeof s);
      next[to] += sizeof s;
    }
  std::vector<Bytes> in = comm.all_to_all(std::move(out));

  // The N sorted streams merged by index, a run of one stream up to the
  // next head of the others at a time (a tracer's chunks make long runs).
  std::vector<size_t> size(ranks), at(ranks, 0);
  size_t total = 0;
  for (size_t r = 0; r < ranks; ++r)
    total += size[r] = r == self ? kept_row.size() : in[r].size() / sizeof(Sent);
  OwnedPhotons owned;
  owned.received = total - size[self];
  owned.photons.reserve(total), owned.tracer_index.reserve(total);
  advise_huge_pages(owned.photons.data(), total * sizeof(Photon));
  advise_huge_pages(owned.tracer_index.data(), total * sizeof(uint32_t));
  owned.photons.resize(total), owned.tracer_index.resize(total);
  auto index = [&](size_t r, size_t i) {
    if (r == self) return kept_index[i];
    uint32_t v;
    std::memcpy(&v, in[r].data() + i * sizeof(Sent) + offsetof(Sent, index), sizeof v);
    return v;
  };
  for (size_t k = 0; k < total;) {
    size_t best = ranks;
    uint64_t bound = uint64_t(1) << 32;  // the other streams' smallest head
    for (size_t r = 0; r < ranks; ++r) {
      if (at[r] == size[r]) continue;
      const uint64_t head = index(r, at[r]);
      if (best == ranks || head < index(best, at[best])) {
        if (best != ranks) bound = std::min(bound, uint64_t(index(best, at[best])));
        best = r;
      } else {
        bound = std::min(bound, head);
      }
    }
    size_t end = at[best];
    while (end < size[best] && index(best, end) < bound) ++end;
    for (size_t i = at[best]; i < end; ++i, ++k) {
      if (best == self) {
        owned.photons[k] = share.photons[kept_row[i]];
        owned.tracer_index[k] = kept_index[i];
        continue;
      }
      const unsigned char* sent = in[best].data() + i * sizeof(Sent);
      std::memcpy(&owned.photons[k], sent + offsetof(Sent, photon), sizeof(Photon));
      std::memcpy(&owned.tracer_index[k], sent + offsetof(Sent, index), sizeof(uint32_t));
    }
    at[best] = end;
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
