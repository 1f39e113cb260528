#include "photon/photon_map_set.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "base/enum_names.h"
#include "base/error.h"
#include "base/morton.h"
#include "indexes/build_indexes.h"
#include "indexes/registry.h"

namespace pmlab {

namespace {
const EnumName<MapMode> kMapModeNames[] = {
    {MapMode::single, "single"},
    {MapMode::topology, "topology"},
    {MapMode::automatic, "auto"},
    {MapMode::merged, "merged"},
};
}  // namespace

MapMode parse_map_mode(const std::string& text) {
  if (auto m = enum_value(kMapModeNames, text)) return *m;
  throw ParamError("maps",
                   ": unknown mode '" + text + "' (known: " + enum_list(kMapModeNames) + ")");
}

const char* map_mode_name(MapMode mode) {
  return enum_name(kMapModeNames, mode);
}

std::string map_mode_list() {
  return enum_list(kMapModeNames, " or ");
}

void check_map_set_params(const MapSetParams& params) {
  if (!(std::isfinite(params.merge_below) && params.merge_below >= 0)) {
    std::ostringstream s;
    s << " must be a finite number >= 0 (a multiple of k), got " << params.merge_below;
    throw ParamError("merge_below", s.str());
  }
}

namespace {

// Rows ahead whose photon the Morton fill prefetches (the reads are random).
constexpr size_t kPrefetch = 16;

std::string percent(double part, double whole) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", whole > 0 ? 100 * part / whole : 0.0);
  return buf;
}

}  // namespace

std::vector<uint64_t> PhotonMapSet::count_photons(const std::vector<Photon>& photons,
                                                  const std::vector<int32_t>& partition_of_polygon,
                                                  uint32_t partitions) {
  const size_t polygons = partition_of_polygon.size();
  std::vector<uint64_t> count(partitions, 0);
  for (const Photon& p : photons) {
    if (p.polygon >= polygons)
      throw InputError("a photon lies on polygon " + std::to_string(p.polygon) +
                       ", the scene has " + std::to_string(polygons));
    int32_t part = partition_of_polygon[p.polygon];
    if (part < 0)
      throw InputError("a photon lies on polygon " + std::to_string(p.polygon) +
                       ", which is degenerate and has no map (photons of another scene?)");
    ++count[size_t(part)];
  }
  return count;
}

PhotonMapSet::PhotonMapSet(const std::vector<Photon>& photons,
                           const std::vector<int32_t>& partition_of_polygon, uint32_t partitions,
                           const MapSetParams& params,
                           const std::vector<uint8_t>& shared_partitions)
    : PhotonMapSet(count_photons(photons, partition_of_polygon, partitions), partition_of_polygon,
                   params, shared_partitions) {
  fill(photons);
}

PhotonMapSet::PhotonMapSet(const std::vector<uint64_t>& count,
                           const std::vector<int32_t>& partition_of_polygon,
                           const MapSetParams& params,
                           const std::vector<uint8_t>& shared_partitions)
    : params_(params), map_of_polygon_(partition_of_polygon.size(), -1) {
  check_map_set_params(params);
  const uint32_t partitions = uint32_t(count.size());
  if (params.mode == MapMode::merged && shared_partitions.size() != partitions)
    throw std::invalid_argument("PhotonMapSet: merged mode needs a shared flag per partition");
  const size_t polygons = partition_of_polygon.size();

  // map_of_partition[part]: its map, or -1.
  std::vector<int32_t> map_of_partition(partitions, -1);
  MapMode mode = params.mode;
  if (mode == MapMode::automatic) {
    uint64_t small = 0, total = std::accumulate(count.begin(), count.end(), uint64_t(0));
    for (uint64_t c : count)
      if (c > 0 && c < params.min_photons) small += c, ++auto_.shared_partitions;
    auto_.shared_photons = small;
    if (double(small) > params.small_fraction * double(total)) {
      mode = MapMode::single;
      auto_.chose = "single";
      auto_.reason = percent(double(small), double(total)) +
                     " of the photons lie in partitions of fewer than " +
                     std::to_string(params.min_photons) + " photons (more than " +
                     percent(params.small_fraction, 1) + "): one map for the scene";
      auto_.shared_partitions = 0, auto_.shared_photons = 0;
    } else {
      auto_.chose = "topology";
      int32_t shared = -1;
      for (uint32_t part = 0; part < partitions; ++part) {
        if (count[part] > 0 && count[part] >= params.min_photons) {
          map_of_partition[part] = int32_t(maps_.size());
          maps_.emplace_back();
          ++auto_.own_maps;
        } else if (count[part] > 0) {
          if (shared < 0) {
            shared = int32_t(maps_.size());
            maps_.emplace_back().shared = true;
          }
          map_of_partition[part] = shared;
        }
      }
      const bool one = auto_.own_maps == 1, one_small = auto_.shared_partitions == 1;
      auto_.reason = std::to_string(auto_.own_maps) +
                     (one ? " partition holds" : " partitions hold") + " at least " +
                     std::to_string(params.min_photons) + " photons and " +
                     (one ? "gets its own map" : "get their own maps");
      if (auto_.shared_partitions > 0)
        auto_.reason += "; " + std::to_string(auto_.shared_partitions) +
                        (one_small ? " smaller one (" : " smaller ones (") +
                        percent(double(small), double(total)) + " of the photons) " +
                        (one_small ? "goes to" : "share") + " one map with the single-map filters";
    }
  }
  if (mode == MapMode::single) {
    maps_.clear();
    maps_.emplace_back().shared = true;
    for (uint32_t part = 0; part < partitions; ++part) map_of_partition[part] = 0;
  } else if (mode == MapMode::topology || mode == MapMode::merged) {
    for (uint32_t part = 0; part < partitions; ++part)
      if (count[part] > 0) {
        map_of_partition[part] = int32_t(maps_.size());
        maps_.emplace_back().shared = mode == MapMode::merged && shared_partitions[part];
      }
  }
  for (size_t poly = 0; poly < polygons; ++poly) {
    int32_t part = partition_of_polygon[poly];
    if (part >= 0) map_of_polygon_[poly] = map_of_partition[size_t(part)];
  }
  planned_.assign(maps_.size(), 0);
  for (uint32_t part = 0; part < partitions; ++part)
    if (map_of_partition[part] >= 0) planned_[size_t(map_of_partition[part])] += count[part];
}

void PhotonMapSet::fill(const std::vector<Photon>& photons,
                        const std::vector<uint32_t>& tracer_index,
                        const std::vector<uint8_t>& owned) {
  if (!tracer_index.empty() && tracer_index.size() != photons.size())
    throw std::invalid_argument("PhotonMapSet::fill: a tracer index per photon");
  std::vector<uint8_t> wanted = owned.empty() ? std::vector<uint8_t>(maps_.size(), 1) : owned;
  if (wanted.size() != maps_.size())
    throw std::invalid_argument("PhotonMapSet::fill: an owned flag per map");
  gather(photons, wanted, tracer_index);
  std::vector<uint32_t> which;
  for (uint32_t m = 0; m < maps_.size(); ++m)
    if (wanted[m]) {
      if (maps_[m].size() != planned_[m])
        throw std::logic_error("PhotonMapSet::fill: map " + std::to_string(m) + " got " +
                               std::to_string(maps_[m].size()) + " photons, the layout counted " +
                               std::to_string(planned_[m]));
      which.push_back(m);
    }
  build(which);
}

void PhotonMapSet::gather(const std::vector<Photon>& photons, const std::vector<uint8_t>& wanted,
                          const std::vector<uint32_t>& tracer_index) {
  // A parallel counting sort, chunk by chunk: count each chunk's photons per
  // map, give each (chunk, map) its range in chunk order, scatter their
  // positions and tracer indices. Every map gets its photons in the tracer's
  // order, whatever the chunks. Few chunks when there are many maps, so that
  // the count table stays small.
  const size_t n = photons.size(), maps = maps_.size();
  const size_t chunks = std::max<size_t>(
      1, std::min({n / 65536, size_t(64), (size_t(1) << 22) / std::max<size_t>(maps, 1)}));
  auto chunk_begin = [&](size_t c) { return n * c / chunks; };
  auto map_of = [&](const Photon& p) {
    int m = p.polygon < map_of_polygon_.size() ? map_of_polygon_[p.polygon] : -1;
    return m >= 0 && wanted[size_t(m)] ? m : -1;
  };
  std::vector<uint32_t> next(chunks * maps, 0);  // counts, then each range's next row
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    uint32_t* count = next.data() + c * maps;  // data(): with no maps next is empty
    for (size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i)
      if (int m = map_of(photons[i]); m >= 0) ++count[m];
  });
  std::vector<uint32_t> which;
  for (size_t m = 0; m < maps; ++m) {
    if (!wanted[m]) continue;
    uint32_t total = 0;
    for (size_t c = 0; c < chunks; ++c) {
      uint32_t k = next[c * maps + m];
      next[c * maps + m] = total;
      total += k;
    }
    PhotonMap& map = maps_[m];
    map.index.reset();  // it may reference the positions about to be replaced
    map.positions.resize(total), map.photon.resize(total);
    which.push_back(uint32_t(m));
  }
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    uint32_t* row = next.data() + c * maps;
    for (size_t i = chunk_begin(c); i < chunk_begin(c + 1); ++i) {
      const Photon& p = photons[i];
      int m = map_of(p);
      if (m < 0) continue;
      PhotonMap& map = maps_[size_t(m)];
      const uint32_t r = row[m]++;
      map.positions[r] = p.position;
      map.photon[r] = uint32_t(i);
    }
  });

  // (map.photon holds the local index until the Morton pass below.)
  // Then each map in Morton order of its positions (ties in tracer order): an
  // estimate reads the payload of its neighbours by row, and in tracer order
  // rows are spatially random, about one cache miss a neighbour; in Morton
  // order neighbours in space are mostly neighbours in memory. The order
  // depends on the map's photons alone, so a map rebuilt by update() is the
  // one built from scratch.
  tbb::parallel_for(size_t(0), which.size(), [&](size_t w) {
    PhotonMap& map = maps_[which[w]];
    const size_t count = map.size();
    std::vector<uint32_t> order = morton_order(map.positions.data(), count);
    map.power.resize(count), map.direction.resize(count), map.polygon.resize(count);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, count), [&](const tbb::blocked_range<size_t>& range) {
          for (size_t r = range.begin(); r != range.end(); ++r) {
            // The photons are read in a random order: ask for one kPrefetch rows ahead.
            if (r + kPrefetch < range.end())
              __builtin_prefetch(&photons[map.photon[order[r + kPrefetch]]]);
            const uint32_t i = map.photon[order[r]];  // the photon for row r, by its local index
            const Photon& p = photons[i];
            order[r] = tracer_index.empty() ? i : tracer_index[i];  // becomes the photon column
            map.positions[r] = p.position;
            map.power[r] = p.power;
            map.direction[r] = p.direction;
            map.polygon[r] = p.polygon;
          }
        });
    map.photon.swap(order);
  });
}

void PhotonMapSet::build(const std::vector<uint32_t>& which) {
  std::vector<IndexBuild> builds;
  for (uint32_t m : which) {
    PhotonMap& map = maps_[m];
    map.index = make_index(params_.index);
    ++map.builds;
    builds.push_back({map.index.get(), map.positions.data(), map.positions.size()});
  }
  build_indexes(builds);
}

std::vector<uint32_t> PhotonMapSet::update(const std::vector<Photon>& photons,
                                           const std::vector<uint32_t>& polygons) {
  for (const Photon& p : photons)
    if (p.polygon >= map_of_polygon_.size())
      throw InputError("update: a photon lies on polygon " + std::to_string(p.polygon) +
                       ", the scene has " + std::to_string(map_of_polygon_.size()));
  std::vector<uint8_t> wanted(maps_.size(), 0);
  for (uint32_t poly : polygons) {
    if (poly >= map_of_polygon_.size())
      throw InputError("update: polygon " + std::to_string(poly) + " is not in the scene (" +
                       std::to_string(map_of_polygon_.size()) + " polygons)");
    if (map_of_polygon_[poly] >= 0) wanted[size_t(map_of_polygon_[poly])] = 1;
  }
  std::vector<uint32_t> which;
  for (uint32_t m = 0; m < maps_.size(); ++m)
    if (wanted[m]) which.push_back(m);
  gather(photons, wanted);
  build(which);
  return which;
}

size_t PhotonMapSet::photons() const {
  size_t n = 0;
  for (const PhotonMap& m : maps_) n += m.size();
  return n;
}

size_t PhotonMapSet::index_bytes() const {
  size_t n = 0;
  for (const PhotonMap& m : maps_) n += m.index ? m.index->memory_bytes() : 0;
  return n;
}

size_t PhotonMapSet::payload_bytes() const {
  size_t n = 0;
  for (const PhotonMap& m : maps_) n += m.payload_bytes();
  return n;
}

}  // namespace pmlab
