// `--maps merged` (photon/map_merge.h): on folded strips and a cube whose
// faces are separate maps at alpha 30, with photon counts set per face,
// which maps merge, in which order, what the record says, which maps the
// map set shares, and that the grouping depends on neither the edge table's
// nor the polygons' order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

#include "base/error.h"
#include "photon/map_merge.h"
#include "photon/partition.h"
#include "photon/photon_map_set.h"
#include "scene/edge_table.h"
#include "scene/mesh.h"
#include "scene/polygon_soup.h"

#include "mesh_builder.h"

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

using test::Builder;

// A strip of unit quads folded along x: quad i runs from profile point i to
// i + 1 in the y-z plane, heading turns[0] + ... + turns[i] degrees, so the
// crease between quads i and i + 1 is turns[i + 1] (each < 180). `order`
// gives the order the quads are added in (default: 0, 1, ...). An isolated
// quad far away is added last when `island`.
Mesh strip(const std::vector<double>& turns, std::vector<size_t> order = {}, bool island = false) {
  const size_t n = turns.size();
  std::vector<Vec3d> profile = {{0, 0, 0}};
  double heading = 0;
  for (size_t i = 0; i < n; ++i) {
    heading += turns[i] * kPi / 180;
    profile.push_back(profile.back() + Vec3d(0, std::cos(heading), std::sin(heading)));
  }
  if (order.empty()) {
    order.resize(n);
    std::iota(order.begin(), order.end(), size_t(0));
  }
  Builder b;
  for (size_t i : order) {
    const Vec3d p = profile[i], q = profile[i + 1];
    b.polygon({p, p + Vec3d(1, 0, 0), q + Vec3d(1, 0, 0), q});
  }
  if (island) b.quad({50, 50, 50}, {0.5, 0, 0}, {0, 0.5, 0});
  return b.mesh();
}

// A cube of half-size 1: faces +x, -x, +y, -y, +z, -z (polygons 0..5), all
// creases 90 degrees.
Mesh cube() {
  Builder b;
  const Vec3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1), c(0, 0, 0);
  b.quad(c + x, y, z), b.quad(c - x, z, y);
  b.quad(c + y, z, x), b.quad(c - y, x, z);
  b.quad(c + z, x, y), b.quad(c - z, y, x);
  return b.mesh();
}

struct Merged {
  Partition partition;
  MergedPartition merged;
};

// Every polygon its own partition at alpha 30 (checked); `photons` per polygon.
Merged merge(const Mesh& mesh, const std::vector<uint64_t>& photons, uint64_t min_photons,
             EdgeTable edges) {
  Merged m;
  PartitionParams pp;
  pp.alpha_deg = 30;
  m.partition = partition_polygons(mesh, edges, pp);
  EXPECT_EQ(m.partition.maps, mesh.polygon_count());
  std::vector<uint64_t> per_part(m.partition.maps, 0);
  for (size_t poly = 0; poly < photons.size(); ++poly)
    per_part[size_t(m.partition.map_of_polygon[poly])] += photons[poly];
  m.merged = merge_small_maps(mesh, edges, m.partition, per_part, min_photons, false);
  return m;
}
Merged merge(const Mesh& mesh, const std::vector<uint64_t>& photons, uint64_t min_photons) {
  return merge(mesh, photons, min_photons, build_edge_table(mesh));
}

// The grouping in terms of faces: for each face, the lowest face of its group.
std::vector<size_t> groups(const MergedPartition& m, const std::vector<size_t>& face_of_polygon) {
  std::map<int32_t, size_t> lowest;
  for (size_t poly = 0; poly < face_of_polygon.size(); ++poly) {
    auto [it, fresh] = lowest.emplace(m.partition_of_polygon[poly], face_of_polygon[poly]);
    if (!fresh) it->second = std::min(it->second, face_of_polygon[poly]);
  }
  std::vector<size_t> g(face_of_polygon.size());
  for (size_t poly = 0; poly < face_of_polygon.size(); ++poly)
    g[face_of_polygon[poly]] = lowest[m.partition_of_polygon[poly]];
  return g;
}
std::vector<size_t> groups(const MergedPartition& m) {
  std::vector<size_t> identity(m.partition_of_polygon.size());
  std::iota(identity.begin(), identity.end(), size_t(0));
  return groups(m, identity);
}

TEST(MapMerge, Threshold) {
  EXPECT_EQ(merge_threshold(2, 200), 400u);
  EXPECT_EQ(merge_threshold(1.001, 200), 201u);  // ceil(200.2)
  EXPECT_EQ(merge_threshold(0, 200), 0u);
  EXPECT_EQ(merge_threshold(0.5, 3), 2u);
  EXPECT_EQ(merge_threshold(1e30, 200), UINT64_MAX);
}

TEST(MapMerge, TheStripIsWhatItSays) {
  // The creases the strip promises, as the partition measures them.
  const Mesh mesh = strip({0, 40, 70});
  ASSERT_EQ(mesh.polygon_count(), 3u);
  EXPECT_NEAR(crease_angle_deg(mesh.normals[0], mesh.normals[1], false), 40, 1e-9);
  EXPECT_NEAR(crease_angle_deg(mesh.normals[1], mesh.normals[2], false), 70, 1e-9);
  EXPECT_EQ(build_edge_table(mesh).manifold, 2u);
}

TEST(MapMerge, ASmallMapMergesAcrossItsSmallestCrease) {
  // 0 -40- 1 -70- 2: quad 1 is small and joins quad 0, not quad 2.
  const Mesh mesh = strip({0, 40, 70});
  const Merged m = merge(mesh, {1000, 100, 900}, 400);
  EXPECT_EQ(groups(m.merged), (std::vector<size_t>{0, 0, 2}));
  ASSERT_EQ(m.merged.partitions, 2u);
  EXPECT_EQ(m.merged.merged, (std::vector<uint8_t>{1, 0}));
  EXPECT_EQ(m.merged.photons, (std::vector<uint64_t>{1100, 900}));
  const MergeRecord& r = m.merged.record;
  EXPECT_EQ(r.min_photons, 400u);
  EXPECT_EQ(r.partitions, 3u);
  EXPECT_EQ(r.maps_before, 3u);
  EXPECT_EQ(r.maps_after, 2u);
  EXPECT_EQ(r.merges, 1u);
  EXPECT_EQ(r.empty_merged, 0u);
  EXPECT_EQ(r.small_left, 0u);
  EXPECT_NEAR(r.largest_crease_deg, 40, 1e-9);

  // Reversed creases: it joins quad 2.
  const Merged other = merge(strip({0, 70, 40}), {1000, 100, 900}, 400);
  EXPECT_EQ(groups(other.merged), (std::vector<size_t>{0, 1, 1}));
  EXPECT_NEAR(other.merged.record.largest_crease_deg, 40, 1e-9);
}

TEST(MapMerge, FewestPhotonsFirstAndMergedCreasesAreTheSmaller) {
  // 0 -40- 1 -50- 2 -60- 3, quad 0 large, the others small at 400.
  // Fewest first: 2 (200) joins 1 across 50 (450, enough); 3 (260) is left
  // with one neighbour, the merged 1+2, across 2's 60: {0}, {1, 2, 3}. Had
  // the lowest id gone first, 1 would have joined 0 and everything one map.
  const Mesh mesh = strip({0, 40, 50, 60});
  const Merged m = merge(mesh, {1000, 250, 200, 260}, 400);
  EXPECT_EQ(groups(m.merged), (std::vector<size_t>{0, 1, 1, 1}));
  EXPECT_EQ(m.merged.merged, (std::vector<uint8_t>{0, 1}));
  EXPECT_EQ(m.merged.photons, (std::vector<uint64_t>{1000, 710}));
  EXPECT_EQ(m.merged.record.merges, 2u);
  EXPECT_EQ(m.merged.record.maps_after, 2u);
  EXPECT_NEAR(m.merged.record.largest_crease_deg, 60, 1e-9);

  // A chain: 0 -80- 1 -40- 2 -50- 3 -85- 4 with 1, 2, 3 small: 1 (100)
  // into 2 across 40 -> 250; then 3 (150, now the fewest) into 2+1 across
  // 50, not into 4 across 85 -> 400, enough.
  const Mesh folded = strip({0, 80, 40, 50, 85});
  const Merged chain = merge(folded, {1000, 100, 150, 150, 1000}, 400);
  EXPECT_EQ(groups(chain.merged), (std::vector<size_t>{0, 1, 1, 1, 4}));
  EXPECT_EQ(chain.merged.record.merges, 2u);
  EXPECT_NEAR(chain.merged.record.largest_crease_deg, 50, 1e-9);
  EXPECT_EQ(chain.merged.record.small_left, 0u);
  // With a threshold of 401 the merged 1+2+3 (400) goes on, across the
  // smaller of its creases (1's 80 to 0, 3's 85 to 4).
  const Merged on = merge(folded, {1000, 100, 150, 150, 1000}, 401);
  EXPECT_EQ(groups(on.merged), (std::vector<size_t>{0, 0, 0, 0, 4}));
  EXPECT_NEAR(on.merged.record.largest_crease_deg, 80, 1e-9);
  EXPECT_EQ(on.merged.record.merges, 3u);
}

TEST(MapMerge, EqualCreasesGoToMorePhotonsThenTheLowestId) {
  // The cube's +z (4) neighbours +x, -x, +y, -y across 90 degrees each.
  const Mesh mesh = cube();
  const Merged more = merge(mesh, {500, 600, 700, 650, 10, 900}, 100);
  EXPECT_EQ(groups(more.merged), (std::vector<size_t>{0, 1, 2, 3, 2, 5}));
  EXPECT_NEAR(more.merged.record.largest_crease_deg, 90, 1e-9);
  const Merged tie = merge(mesh, {500, 600, 700, 700, 10, 900}, 100);
  EXPECT_EQ(groups(tie.merged), (std::vector<size_t>{0, 1, 2, 3, 2, 5}));
  const Merged tie2 = merge(mesh, {500, 700, 600, 700, 10, 900}, 100);
  EXPECT_EQ(groups(tie2.merged), (std::vector<size_t>{0, 1, 2, 3, 1, 5}));
}

TEST(MapMerge, ASmallMapWithoutNeighboursStays) {
  // The island (polygon 2) shares no edge; the strip is large enough.
  const Mesh mesh = strip({0, 40}, {}, true);
  ASSERT_EQ(mesh.polygon_count(), 3u);
  const Merged m = merge(mesh, {1000, 1000, 10}, 400);
  EXPECT_EQ(groups(m.merged), (std::vector<size_t>{0, 1, 2}));
  EXPECT_EQ(m.merged.record.merges, 0u);
  EXPECT_EQ(m.merged.record.small_left, 1u);
  EXPECT_EQ(m.merged.record.largest_crease_deg, 0);
  EXPECT_EQ(m.merged.merged, (std::vector<uint8_t>{0, 0, 0}));
  // Everything small: the strip becomes one map, the island stays alone.
  const Merged all = merge(mesh, {10, 20, 10}, 400);
  EXPECT_EQ(groups(all.merged), (std::vector<size_t>{0, 0, 2}));
  EXPECT_EQ(all.merged.record.small_left, 2u);
  EXPECT_NE(merge_summary(all.merged.record).find("2 maps stay below"), std::string::npos)
      << merge_summary(all.merged.record);
}

TEST(MapMerge, ZeroMergesNothing) {
  const Mesh mesh = strip({0, 40, 70});
  const Merged m = merge(mesh, {1000, 0, 1}, 0);
  EXPECT_EQ(groups(m.merged), (std::vector<size_t>{0, 1, 2}));
  EXPECT_EQ(m.merged.partition_of_polygon, m.partition.map_of_polygon);
  EXPECT_EQ(m.merged.record.merges, 0u);
  EXPECT_EQ(m.merged.record.maps_before, 2u);  // the photonless quad has no map
  EXPECT_EQ(m.merged.record.maps_after, 2u);
}

TEST(MapMerge, PhotonlessPartitionsMergeFirstAndGetTheirNeighboursMap) {
  // 0 -40- 1 -70- 2, quad 1 without photons: it joins 0, and its polygon is
  // searched in the (shared) merged map instead of having none.
  const Mesh mesh = strip({0, 40, 70});
  const Merged m = merge(mesh, {1000, 0, 1000}, 400);
  EXPECT_EQ(groups(m.merged), (std::vector<size_t>{0, 0, 2}));
  EXPECT_EQ(m.merged.record.maps_before, 2u);
  EXPECT_EQ(m.merged.record.maps_after, 2u);
  EXPECT_EQ(m.merged.record.merges, 1u);
  EXPECT_EQ(m.merged.record.empty_merged, 1u);

  std::vector<Photon> photons;
  for (uint32_t poly : {0u, 2u})
    for (int i = 0; i < 1000; ++i)
      photons.push_back({Vec3f(float(i) * 1e-3f, float(poly), 0), Rgb(1), Vec3f(0, 0, -1), poly});
  MapSetParams p;
  p.mode = MapMode::merged;
  PhotonMapSet maps(photons, m.merged.partition_of_polygon, m.merged.partitions, p,
                    m.merged.merged);
  ASSERT_EQ(maps.maps(), 2u);
  EXPECT_EQ(maps.map_of(1), maps.map_of(0));
  EXPECT_TRUE(maps.map(size_t(maps.map_of(0))).shared);
  EXPECT_FALSE(maps.map(size_t(maps.map_of(2))).shared);
  // Topology over the same partition gives quad 1 no map.
  p.mode = MapMode::topology;
  PhotonMapSet topo(photons, m.partition.map_of_polygon, m.partition.maps, p);
  EXPECT_EQ(topo.map_of(1), -1);
}

TEST(MapMerge, MergedMapsAreSharedTheOthersNot) {
  const Mesh mesh = cube();
  const std::vector<uint64_t> counts = {500, 600, 700, 650, 10, 20};
  const Merged m = merge(mesh, counts, 100);
  // +z (10) joins +y (700, the most of its neighbours), then -z (20) joins
  // +y too: of its neighbours +x, -x, +y, -y, +y now holds the most (710).
  EXPECT_EQ(groups(m.merged), (std::vector<size_t>{0, 1, 2, 3, 2, 2}));
  std::vector<Photon> photons;
  for (uint32_t poly = 0; poly < 6; ++poly)
    for (uint64_t i = 0; i < counts[poly]; ++i)
      photons.push_back({Vec3f(mesh.normals[poly]) + Vec3f(float(i) * 1e-4f, 0, 0), Rgb(1),
                         -Vec3f(mesh.normals[poly]), poly});
  MapSetParams p;
  p.mode = MapMode::merged;
  PhotonMapSet maps(photons, m.merged.partition_of_polygon, m.merged.partitions, p,
                    m.merged.merged);
  ASSERT_EQ(maps.maps(), 4u);
  EXPECT_EQ(maps.photons(), photons.size());
  for (uint32_t f = 0; f < 6; ++f) {
    const PhotonMap& map = maps.map(size_t(maps.map_of(f)));
    EXPECT_EQ(map.shared, f == 2 || f == 4 || f == 5) << "face " << f;
    EXPECT_EQ(map.size(), f == 2 || f == 4 || f == 5 ? 730u : counts[f]) << "face " << f;
  }
  // Merged mode without the flags is a programming error.
  EXPECT_THROW(PhotonMapSet(photons, m.merged.partition_of_polygon, m.merged.partitions, p),
               std::invalid_argument);
}

TEST(MapMerge, MergeBelowIsChecked) {
  MapSetParams p;
  for (double bad : {-1.0, std::nan(""), HUGE_VAL}) {
    p.merge_below = bad;
    try {
      check_map_set_params(p);
      ADD_FAILURE() << bad << " passed";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.param(), "merge_below");
    }
  }
  p.merge_below = 0;
  EXPECT_NO_THROW(check_map_set_params(p));
}

TEST(MapMerge, TheEdgeTablesOrderDoesNotMatter) {
  const Mesh mesh = strip({0, 40, 50, 60, 45, 55, 65, 35});
  const std::vector<uint64_t> counts = {1000, 250, 200, 260, 90, 300, 120, 80};
  const Merged base = merge(mesh, counts, 400);
  EXPECT_GT(base.merged.record.merges, 2u);
  std::mt19937 rng(3);
  for (int t = 0; t < 5; ++t) {
    EdgeTable edges = build_edge_table(mesh);
    std::shuffle(edges.edges.begin(), edges.edges.end(), rng);
    const Merged m = merge(mesh, counts, 400, edges);
    EXPECT_EQ(m.merged.partition_of_polygon, base.merged.partition_of_polygon);
    EXPECT_EQ(m.merged.merged, base.merged.merged);
    EXPECT_EQ(m.merged.photons, base.merged.photons);
    EXPECT_EQ(m.merged.record.largest_crease_deg, base.merged.record.largest_crease_deg);
  }
}

TEST(MapMerge, ThePolygonsOrderDoesNotChangeTheGrouping) {
  // No two creases or counts alike, so no tie falls to an id.
  const std::vector<double> turns = {0, 40, 50, 60, 45, 55, 65, 35};
  const std::vector<uint64_t> counts = {1000, 250, 200, 260, 90, 300, 120, 80};
  const Merged base = merge(strip(turns), counts, 400);
  std::vector<size_t> order(turns.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::mt19937 rng(5);
  for (int t = 0; t < 5; ++t) {
    std::shuffle(order.begin(), order.end(), rng);
    const Mesh mesh = strip(turns, order);
    std::vector<uint64_t> polygon_counts(order.size());
    for (size_t poly = 0; poly < order.size(); ++poly) polygon_counts[poly] = counts[order[poly]];
    const Merged m = merge(mesh, polygon_counts, 400);
    EXPECT_EQ(groups(m.merged, order), groups(base.merged));
    EXPECT_EQ(m.merged.record.merges, base.merged.record.merges);
    EXPECT_EQ(m.merged.record.maps_after, base.merged.record.maps_after);
  }
}

}  // namespace
}  // namespace pmlab
