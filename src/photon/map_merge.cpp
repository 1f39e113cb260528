#include "photon/map_merge.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "base/union_find.h"

namespace pmlab {

std::string merge_summary(const MergeRecord& r) {
  std::ostringstream s;
  s << r.merges << (r.merges == 1 ? " merge" : " merges") << " of maps below " << r.min_photons
    << " photons";
  if (r.merges) s << ", across creases of at most " << r.largest_crease_deg << " degrees";
  s << ": " << r.maps_before << " maps before, " << r.maps_after << " after";
  if (r.empty_merged)
    s << " (" << r.empty_merged << " partitions without photons merged into a neighbour's map)";
  if (r.small_left)
    s << "; " << r.small_left << (r.small_left == 1 ? " map stays" : " maps stay")
      << " below, with no neighbour left";
  return s.str();
}

uint64_t merge_threshold(double merge_below, size_t k) {
  const double t = std::ceil(merge_below * double(k));
  // 2^64 as a double: anything at or above it saturates.
  if (!(t < 18446744073709551616.0)) return UINT64_MAX;
  return t > 0 ? uint64_t(t) : 0;
}

MergedPartition merge_small_maps(const Mesh& mesh, const EdgeTable& edges,
                                 const Partition& partition,
                                 const std::vector<uint64_t>& photons_per_partition,
                                 uint64_t min_photons, bool unoriented) {
  const uint32_t n = partition.maps;
  if (photons_per_partition.size() != n)
    throw std::invalid_argument("merge_small_maps: a photon count per partition is needed");
  const std::vector<int32_t>& part_of = partition.map_of_polygon;

  // The crease to each neighbour, by neighbour id (ordered, so that every
  // walk below is in id order whatever the edge table's order).
  std::vector<std::map<uint32_t, double>> crease(n);
  auto note = [](std::map<uint32_t, double>& m, uint32_t other, double deg) {
    auto [it, fresh] = m.emplace(other, deg);
    if (!fresh) it->second = std::min(it->second, deg);
  };
  for (const Edge& e : edges.edges) {
    if (e.count < 2) continue;
    const EdgeUse* uses = &edges.uses[e.first];
    for (uint32_t i = 0; i < e.count; ++i)
      for (uint32_t j = i + 1; j < e.count; ++j) {
        const uint32_t p = uses[i].polygon, q = uses[j].polygon;
        const int32_t a = part_of[p], b = part_of[q];
        if (a < 0 || b < 0 || a == b) continue;
        const double deg = crease_angle_deg(mesh.normals[p], mesh.normals[q], unoriented);
        note(crease[size_t(a)], uint32_t(b), deg);
        note(crease[size_t(b)], uint32_t(a), deg);
      }
  }

  MergedPartition out;
  MergeRecord& rec = out.record;
  rec.min_photons = min_photons;
  rec.partitions = n;
  std::vector<uint64_t> count = photons_per_partition;
  for (uint64_t c : count) rec.maps_before += c > 0;

  // The groups merged so far; which partitions stand (keep their own
  // creases and counts) is the loop's business, not the sets'.
  UnionFind groups(n);
  // The standing partitions below the threshold, fewest photons first, then lowest id.
  std::set<std::pair<uint64_t, uint32_t>> small;
  for (uint32_t a = 0; a < n; ++a)
    if (count[a] < min_photons) small.emplace(count[a], a);
  while (!small.empty()) {
    const uint32_t a = small.begin()->second;
    small.erase(small.begin());
    // Without neighbours it stays as it is: merging others never gives it one.
    if (crease[a].empty()) continue;
    uint32_t b = 0;
    double deg = 0;
    bool first = true;
    for (const auto& [c, d] : crease[a])  // id order: the first of equals is the lowest id
      if (first || d < deg || (d == deg && count[c] > count[b])) b = c, deg = d, first = false;

    // a into b.
    if (count[b] < min_photons) small.erase({count[b], b});
    rec.empty_merged += count[a] == 0;
    ++rec.merges;
    rec.largest_crease_deg = std::max(rec.largest_crease_deg, deg);
    count[b] += count[a];
    count[a] = 0;
    groups.unite(a, b);
    std::map<uint32_t, double> from = std::move(crease[a]);
    crease[a].clear();
    crease[b].erase(a);
    for (const auto& [c, d] : from) {
      if (c == b) continue;
      crease[c].erase(a);
      note(crease[c], b, d);
      note(crease[b], c, d);
    }
    if (count[b] < min_photons) small.emplace(count[b], b);
  }

  // Dense new ids in order of each group's lowest polygon.
  std::vector<int32_t> new_id(n, -1);
  std::vector<uint32_t> members;
  out.partition_of_polygon.assign(part_of.size(), -1);
  for (size_t poly = 0; poly < part_of.size(); ++poly) {
    if (part_of[poly] < 0) continue;
    int32_t& id = new_id[groups.find(uint32_t(part_of[poly]))];
    if (id < 0) {
      id = int32_t(out.partitions++);
      out.photons.push_back(0);
      members.push_back(0);
    }
    out.partition_of_polygon[poly] = id;
  }
  // Partitions own at least one polygon each, so every one has a group.
  for (uint32_t a = 0; a < n; ++a) {
    const int32_t id = new_id[groups.find(a)];
    if (id < 0) continue;
    ++members[size_t(id)];
    out.photons[size_t(id)] += photons_per_partition[a];
  }
  out.merged.resize(out.partitions);
  for (uint32_t i = 0; i < out.partitions; ++i) {
    out.merged[i] = members[i] > 1;
    rec.maps_after += out.photons[i] > 0;
    rec.small_left += out.photons[i] > 0 && out.photons[i] < min_photons;
  }
  return out;
}

}  // namespace pmlab
