// The photon maps of a scene: one for all photons (`single`, the usual
// method), one per partition (`topology`, the paper), or `auto`, which gives
// a partition its own map only when it holds enough photons to be worth one,
// or `merged`, one per partition after small ones merged (photon/map_merge.h).
// Every map is a PointIndex of the registry, built in parallel, largest first.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "indexes/index.h"
#include "photon/photon.h"

namespace pmlab {

enum class MapMode { single, topology, automatic, merged };
// The names of kMapModeNames; ParamError naming maps for another.
MapMode parse_map_mode(const std::string& text);
const char* map_mode_name(MapMode mode);
std::string map_mode_list();  // "single, topology, auto or merged"

struct MapSetParams {
  MapMode mode = MapMode::topology;
  // A registry spec (indexes/registry.h). bucketkd gives jensen's answers
  // several times faster (experiments/RESULTS.md, issue 16); the paper's
  // figures name jensen.
  std::string index = "bucketkd";
  // auto: a partition with fewer photons goes to one shared map, searched
  // with the single-map filters, and when more than `small_fraction` of the
  // photons would be in such partitions the whole scene uses one map.
  size_t min_photons = 1000;
  double small_fraction = 0.5;
  // merged: a map with fewer than ceil(merge_below * k) photons merges into
  // a neighbour (photon/map_merge.h); finite, >= 0 (0 merges nothing).
  double merge_below = 2;
};

// ParamError naming merge_below when it is not finite or below 0.
void check_map_set_params(const MapSetParams& params);

// One map: the photons' payload by local row (the index's build input, in
// Morton order of the positions, ties in tracer order: photon_map_set.cpp)
// and the index over their positions.
struct PhotonMap {
  std::vector<Vec3f> positions;   // kept: back ends may reference them
  std::vector<Rgb> power;         // incident flux
  std::vector<Vec3f> direction;   // of travel, for the front-side filter
  std::vector<uint32_t> photon;   // its index in the tracer's list (the precompute stride)
  std::vector<uint32_t> polygon;  // the polygon it hit (the precomputation's normal)
  std::unique_ptr<PointIndex> index;
  // Holds photons of differently oriented surfaces (single mode, auto's
  // shared map, a merged mode's map made of several partitions): lookups add
  // the disc filter, precomputed photons a normal.
  bool shared = false;
  size_t builds = 0;  // how often its index was built (the partial-rebuild test reads it)

  // Bytes a photon takes in the arrays above.
  static constexpr size_t kPayloadBytes =
      sizeof(Vec3f) + sizeof(Rgb) + sizeof(Vec3f) + 2 * sizeof(uint32_t);
  size_t size() const { return positions.size(); }
  size_t payload_bytes() const { return size() * kPayloadBytes; }
};

// What `auto` chose, and why, for the JSON.
struct AutoChoice {
  std::string chose;  // "single" or "topology"
  std::string reason;
  size_t own_maps = 0, shared_partitions = 0;
  uint64_t shared_photons = 0;
};

class PhotonMapSet {
 public:
  // partition_of_polygon: a partition id per polygon (-1: none, such as a
  // degenerate polygon), `partitions` ids in all; single mode uses only the
  // -1s. InputError for a photon on a polygon out of range. merged mode:
  // the partition is the merged one (MergedPartition), and shared_partitions
  // (its `merged`, one flag per partition) says which maps are shared;
  // otherwise it is ignored.
  PhotonMapSet(const std::vector<Photon>& photons, const std::vector<int32_t>& partition_of_polygon,
               uint32_t partitions, const MapSetParams& params,
               const std::vector<uint8_t>& shared_partitions = {});

  // The layout alone, decided from the photons per partition (a distributed
  // run's, summed over its ranks): which maps exist, which polygon searches
  // which, auto's choice. No map holds photons until fill(). The arguments
  // are the constructor's, partition_photons.size() partitions.
  PhotonMapSet(const std::vector<uint64_t>& partition_photons,
               const std::vector<int32_t>& partition_of_polygon, const MapSetParams& params,
               const std::vector<uint8_t>& shared_partitions = {});

  // Gathers and builds the maps m with owned[m] (every map when owned is
  // empty) from `photons`, photons[i] being the tracer's photon
  // tracer_index[i] (increasing; empty: i), which the maps' photon column
  // holds. A distributed run's rank fills the maps it owns, each from all of
  // its photons, and the others stay empty, without an index.
  // std::logic_error when an owned map's photons are not the layout's count.
  void fill(const std::vector<Photon>& photons, const std::vector<uint32_t>& tracer_index = {},
            const std::vector<uint8_t>& owned = {});

  // Photons per partition (InputError for a photon on a polygon out of
  // range or without a partition: photons of another scene).
  static std::vector<uint64_t> count_photons(const std::vector<Photon>& photons,
                                             const std::vector<int32_t>& partition_of_polygon,
                                             uint32_t partitions);

  // Photons per map as the layout counted them (the whole run's, filled or not).
  const std::vector<uint64_t>& planned_photons() const { return planned_; }

  MapMode mode() const { return params_.mode; }
  const MapSetParams& params() const { return params_; }
  size_t maps() const { return maps_.size(); }
  const PhotonMap& map(size_t i) const { return maps_[i]; }
  // The map a lookup on this polygon searches; -1 when it has none (a
  // degenerate polygon, or a partition no photon reached).
  int map_of(uint32_t polygon) const { return map_of_polygon_[polygon]; }
  const std::vector<int32_t>& map_of_polygon() const { return map_of_polygon_; }
  const AutoChoice& auto_choice() const { return auto_; }
  size_t photons() const;

  // The paper's animation point: the photons of `polygons` changed, so the
  // maps they belong to are gathered again from `photons` and rebuilt; the
  // other maps are left as they are (their photons are taken as unchanged).
  // Returns the maps rebuilt. Which maps exist is not revisited.
  std::vector<uint32_t> update(const std::vector<Photon>& photons,
                               const std::vector<uint32_t>& polygons);

  size_t index_bytes() const;
  size_t payload_bytes() const;

 private:
  void gather(const std::vector<Photon>& photons, const std::vector<uint8_t>& wanted,
              const std::vector<uint32_t>& tracer_index = {});
  void build(const std::vector<uint32_t>& which);

  MapSetParams params_;
  std::vector<int32_t> map_of_polygon_;
  std::vector<PhotonMap> maps_;
  std::vector<uint64_t> planned_;  // per map
  AutoChoice auto_;
};

}  // namespace pmlab
