#include "photon/partition.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "base/error.h"
#include "base/union_find.h"
#include "scene/edge_overlaps.h"

namespace pmlab {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kZeroAngleDeg = 1e-6;

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

double crease_angle_deg(const Vec3d& n1, const Vec3d& n2, bool unoriented) {
  double c = dot(n1, n2);
  if (unoriented) c = std::fabs(c);
  const double deg = std::atan2(length(cross(n1, n2)), c) * (180 / kPi);
  return deg < kZeroAngleDeg ? 0 : deg;
}

void check_partition_params(const PartitionParams& params) {
  if (!(params.alpha_deg >= 0 && params.alpha_deg <= 180))
    throw ParamError("alpha",
                     " must be an angle in [0, 180] degrees, got " + text(params.alpha_deg));
  if (!(params.seam_tolerance > 0 && params.seam_tolerance < 1))
    throw ParamError("seam_tolerance",
                     " must be a fraction of the bounding-box diagonal in (0, 1), got " +
                         text(params.seam_tolerance));
}

Partition partition_polygons(const Mesh& mesh, const EdgeTable& edges,
                             const PartitionParams& params) {
  check_partition_params(params);
  const size_t n = mesh.polygon_count();
  Partition part;
  UnionFind sets(n);
  auto passes = [&](uint32_t p, uint32_t q) {
    return crease_angle_deg(mesh.normals[p], mesh.normals[q], params.unoriented) <=
           params.alpha_deg;
  };

  part.edge_class.assign(edges.edges.size(), EdgeClass::boundary);
  for (size_t i = 0; i < edges.edges.size(); ++i) {
    const Edge& e = edges.edges[i];
    if (e.count < 2) continue;
    const EdgeUse* uses = &edges.uses[e.first];
    long forward = 0;
    bool connected = false;
    for (uint32_t i = 0; i < e.count; ++i) {
      forward += uses[i].forward;
      for (uint32_t j = i + 1; j < e.count; ++j)
        if (passes(uses[i].polygon, uses[j].polygon)) {
          sets.unite(uses[i].polygon, uses[j].polygon);
          connected = true;
        }
    }
    part.connected_edges += connected;
    part.edge_class[i] = connected ? EdgeClass::connected : EdgeClass::crease;
    const long backward = long(e.count) - forward;
    part.inconsistent_edges += std::abs(forward - backward) > 1;
  }

  if (params.seams) {
    const double diagonal = length(mesh.bbox_max - mesh.bbox_min);
    for (const EdgeOverlap& o : find_edge_overlaps(mesh, edges, params.seam_tolerance * diagonal)) {
      const uint32_t p = edges.uses[edges.edges[o.edge_a].first].polygon;
      const uint32_t q = edges.uses[edges.edges[o.edge_b].first].polygon;
      ++part.seam_overlaps;
      part.inconsistent_seam_edges += o.same_direction;
      const bool pass = passes(p, q);
      // An overlap makes both edges shared; one that passes connects them.
      for (const uint32_t edge : {o.edge_a, o.edge_b}) {
        EdgeClass& c = part.edge_class[edge];
        if (pass)
          c = EdgeClass::connected;
        else if (c == EdgeClass::boundary)
          c = EdgeClass::crease;
      }
      if (pass) {
        sets.unite(p, q);
        ++part.seam_edges;
      }
    }
  }

  // Dense ids in order of each set's lowest polygon.
  part.map_of_polygon.assign(n, -1);
  std::vector<int32_t> map_of_root(n, -1);
  for (uint32_t p = 0; p < n; ++p) {
    if (mesh.degenerate[p]) {
      ++part.degenerate_polygons;
      continue;
    }
    int32_t& id = map_of_root[sets.find(p)];
    if (id < 0) {
      id = int32_t(part.maps++);
      part.polygons_per_map.push_back(0);
    }
    part.map_of_polygon[p] = id;
    ++part.polygons_per_map[size_t(id)];
  }
  if (part.maps > 0)
    part.largest_map_polygons =
        *std::max_element(part.polygons_per_map.begin(), part.polygons_per_map.end());
  return part;
}

std::vector<uint64_t> photons_per_map(const Partition& partition,
                                      const std::vector<Photon>& photons) {
  std::vector<uint64_t> counts(partition.maps, 0);
  for (size_t i = 0; i < photons.size(); ++i) {
    const uint32_t p = photons[i].polygon;
    if (p >= partition.map_of_polygon.size() || partition.map_of_polygon[p] < 0)
      throw InputError("photon " + std::to_string(i) + " lies on polygon " + std::to_string(p) +
                       ", which " +
                       (p >= partition.map_of_polygon.size()
                            ? "the scene does not have (" +
                                  std::to_string(partition.map_of_polygon.size()) + " polygons)"
                            : std::string("is degenerate")) +
                       ": photons of another scene?");
    ++counts[size_t(partition.map_of_polygon[p])];
  }
  return counts;
}

void write_faces_csv(std::ostream& os, const Partition& partition) {
  os << "polygon,map\n";
  for (size_t p = 0; p < partition.map_of_polygon.size(); ++p)
    os << p << ',' << partition.map_of_polygon[p] << '\n';
}

}  // namespace pmlab
