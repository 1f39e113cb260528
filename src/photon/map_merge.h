// `--maps merged`: the paper's partition, then every map with too few photons
// for the estimate's k merges into a neighbouring map across its smallest
// crease, so that no map is a source of error by its size alone (issue 17;
// docs/pipeline.md, "Merged maps").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "photon/partition.h"
#include "scene/edge_table.h"
#include "scene/mesh.h"

namespace pmlab {

// What the merging did, for the JSON and the text summary.
struct MergeRecord {
  uint64_t min_photons = 0;       // the threshold: ceil(merge_below * k)
  uint32_t partitions = 0;        // the partition's, holding photons or not
  uint32_t maps_before = 0;       // partitions holding photons: the maps topology builds
  uint32_t maps_after = 0;        // merged partitions holding photons: the maps built
  uint32_t merges = 0;            // merges done (those of photonless partitions included)
  uint32_t empty_merged = 0;      // of them, partitions without photons merged into a neighbour
  uint32_t small_left = 0;        // maps still below min_photons: no neighbour was left to them
  double largest_crease_deg = 0;  // the largest crease crossed (0 without merges)
};

struct MergedPartition {
  std::vector<int32_t> partition_of_polygon;  // -1 where the partition has -1
  uint32_t partitions = 0;
  // Per new partition: 1 when it is made of two or more of the partition's
  // (its map is shared: it holds photons of differently oriented surfaces).
  std::vector<uint8_t> merged;
  std::vector<uint64_t> photons;  // per new partition
  MergeRecord record;
};

// One sentence for the text summary, like auto's reason.
std::string merge_summary(const MergeRecord& record);

// ceil(merge_below * k), saturating at UINT64_MAX.
uint64_t merge_threshold(double merge_below, size_t k);

// The rule, serial and deterministic. Two partitions are neighbours when
// polygons of both share an edge of `edges`; the crease between them is the
// smallest crease_angle_deg (unoriented as given) over such polygon pairs.
// While a partition holds fewer than min_photons photons and has a neighbour,
// the one with the fewest photons (ties: the lowest id) merges into its
// neighbour across the smallest crease (ties: the one with more photons,
// then the lowest id); the merged partition keeps the neighbour's id, its
// photons are the sum, its crease to a third partition the smaller of the
// two. Partitions without photons take part like any other, so they merge
// first and their polygons get their neighbour's map instead of none.
// --seams connections are not neighbours here: only shared edges are.
// New ids are dense, numbered in the order of each group's lowest polygon,
// so the grouping does not depend on the edge table's order.
// photons_per_partition: partition.maps counts (photons_per_map).
MergedPartition merge_small_maps(const Mesh& mesh, const EdgeTable& edges,
                                 const Partition& partition,
                                 const std::vector<uint64_t>& photons_per_partition,
                                 uint64_t min_photons, bool unoriented);

}  // namespace pmlab
