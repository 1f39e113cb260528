#include "accuracy/sample_set.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <iterator>
#include <sstream>
#include <tuple>

#include "base/csv.h"
#include "base/enum_names.h"
#include "base/error.h"
#include "base/points_csv.h"
#include "base/rng.h"
#include "base/sampling.h"
#include "scene/surface_area.h"

namespace pmlab {

namespace {

// Streams of the edge points start here, after any count of area points.
constexpr uint64_t kEdgeStreams = uint64_t(1) << 48;
// Tries to place one edge point inside its polygon before giving up.
constexpr int kEdgeTries = 1000;
// Caps the grid's pieces when d is tiny against the edges: the pieces get
// longer (and the cells larger) instead of more numerous.
constexpr double kMaxPieces = 1 << 22;

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Vec3d vertex(const Mesh& mesh, uint32_t v) {
  return Vec3d(mesh.positions[v]);
}

double distance_to_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len2 = length_squared(ab);
  const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return length(p - (a + ab * t));
}

// Pieces of the crease and boundary edges, filed by the grid cell of their
// midpoints, sorted by cell.
class EdgeGrid {
 public:
  EdgeGrid(const Mesh& mesh, const EdgeTable& edges, const std::vector<EdgeClass>& edge_class,
           double d)
      : mesh_(mesh), edges_(edges), edge_class_(edge_class), d_(d) {
    double total = 0;
    for (size_t i = 0; i < edges.edges.size(); ++i)
      if (edge_class[i] != EdgeClass::connected) total += edge_length(i);
    const double diagonal = length(mesh.bbox_max - mesh.bbox_min);
    // Pieces at most `piece` long: a point within d <= piece of one lies
    // within 1.5 piece of its midpoint, so in a neighbouring cell.
    const double piece = std::max({d, total / kMaxPieces, 1e-9 * diagonal});
    cell_ = 1.5 * piece;
    for (size_t i = 0; i < edges.edges.size(); ++i) {
      if (edge_class[i] == EdgeClass::connected) continue;
      const auto [a, b] = segment(i);
      const size_t k = size_t(std::max(1.0, std::ceil(edge_length(i) / piece)));
      for (size_t j = 0; j < k; ++j)
        entries_.push_back({cell_of(a + (b - a) * ((double(j) + 0.5) / double(k))), uint32_t(i)});
    }
    std::sort(entries_.begin(), entries_.end());
  }

  Region region(const Vec3d& p) const {
    const Cell c = cell_of(p);
    bool boundary = false;
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const Cell n{std::get<0>(c) + dx, std::get<1>(c) + dy, std::get<2>(c) + dz};
          auto it = std::lower_bound(entries_.begin(), entries_.end(), Entry{n, 0});
          for (; it != entries_.end() && it->first == n; ++it) {
            const EdgeClass cls = edge_class_[it->second];
            if (cls == EdgeClass::boundary && boundary) continue;  // known already
            const auto [a, b] = segment(it->second);
            if (!(distance_to_segment(p, a, b) <= d_)) continue;
            if (cls == EdgeClass::crease) return Region::crease;  // crease wins
            boundary = true;
          }
        }
    return boundary ? Region::boundary : Region::interior;
  }

 private:
  using Cell = std::tuple<int64_t, int64_t, int64_t>;
  using Entry = std::pair<Cell, uint32_t>;

  std::pair<Vec3d, Vec3d> segment(size_t edge) const {
    const Edge& e = edges_.edges[edge];
    return {vertex(mesh_, e.v0), vertex(mesh_, e.v1)};
  }
  double edge_length(size_t edge) const {
    const auto [a, b] = segment(edge);
    return length(b - a);
  }
  Cell cell_of(const Vec3d& p) const {
    return {int64_t(std::floor(p.x / cell_)), int64_t(std::floor(p.y / cell_)),
            int64_t(std::floor(p.z / cell_))};
  }

  const Mesh& mesh_;
  const EdgeTable& edges_;
  const std::vector<EdgeClass>& edge_class_;
  double d_, cell_ = 1;
  std::vector<Entry> entries_;
};

// One side of a crease or boundary edge: the edge and one of its sampled
// polygons, walking it forward (v0 -> v1) or not.
struct EdgeSide {
  uint32_t edge, polygon;
  bool forward;
};

// Stratum i of m of the area CDF, then a uniform point in its triangle.
SamplePoint area_point(const Mesh& mesh, const SurfaceArea& area, size_t i, size_t m,
                       uint64_t seed) {
  Rng rng(seed, i);
  const double u = (double(i) + double(rng.uniform())) / double(m) * area.total();
  const uint32_t t = area.triangle_at(u);
  const auto& tr = mesh.triangles[t];
  const uint32_t poly = mesh.triangle_polygon[t];
  const Vec3f p =
      uniform_on_triangle(mesh.positions[tr[0]], mesh.positions[tr[1]], mesh.positions[tr[2]], rng);
  return {{p, Vec3f(mesh.normals[poly]), poly}, Region::interior, false};
}

// The point of the polygon's surface over p seen along the polygon's normal
// n: the polygon's triangles and p projected on the plane normal to n, the
// triangle that holds p found by its barycentric coordinates and p lifted
// onto that triangle (so a polygon that is not quite planar still holds
// it). False when no triangle holds p: it lies outside the polygon.
bool lift_onto_polygon(const Mesh& mesh, uint32_t polygon, const Vec3d& p, Vec3d& out) {
  const Vec3d& n = mesh.normals[polygon];
  const Vec3d t1 =
      normalize(std::fabs(n.x) < 0.5 ? cross(n, Vec3d(1, 0, 0)) : cross(n, Vec3d(0, 1, 0)));
  const Vec3d t2 = cross(n, t1);
  const auto plane = [&](const Vec3d& v) {
    return std::pair<double, double>(dot(v, t1), dot(v, t2));
  };
  const auto [px, py] = plane(p);
  // Triangles come in polygon order (build_mesh).
  const auto run =
      std::equal_range(mesh.triangle_polygon.begin(), mesh.triangle_polygon.end(), polygon);
  for (auto it = run.first; it != run.second; ++it) {
    const auto& t = mesh.triangles[size_t(it - mesh.triangle_polygon.begin())];
    const Vec3d a = vertex(mesh, t[0]), b = vertex(mesh, t[1]), c = vertex(mesh, t[2]);
    const auto [ax, ay] = plane(a);
    const auto [bx, by] = plane(b);
    const auto [cx, cy] = plane(c);
    const double det = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay);
    if (det == 0) continue;
    const double u = ((px - ax) * (cy - ay) - (cx - ax) * (py - ay)) / det;
    const double v = ((bx - ax) * (py - ay) - (px - ax) * (by - ay)) / det;
    // A hair of slack: a point on an edge shared by two triangles is in.
    constexpr double kSlack = 1e-9;
    if (u >= -kSlack && v >= -kSlack && u + v <= 1 + kSlack) {
      out = a + (b - a) * u + (c - a) * v;
      return true;
    }
  }
  return false;
}

// A point within d of a side, inside its polygon: false after kEdgeTries.
bool edge_point(const Mesh& mesh, const EdgeTable& edges, const std::vector<EdgeSide>& sides,
                const std::vector<double>& cdf, double d, uint64_t stream, uint64_t seed,
                SamplePoint& out) {
  Rng rng(seed, stream);
  for (int k = 0; k < kEdgeTries; ++k) {
    const double u = double(rng.uniform()) * cdf.back();
    const size_t j = std::min(size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                              sides.size() - 1);
    const EdgeSide& s = sides[j];
    const Edge& e = edges.edges[s.edge];
    const Vec3d a = vertex(mesh, e.v0), b = vertex(mesh, e.v1);
    const Vec3d& n = mesh.normals[s.polygon];
    // Newell normals follow the winding: the polygon lies to the left of its
    // edges seen from the front, along cross(n, direction of walk).
    const Vec3d inward = normalize(cross(n, s.forward ? b - a : a - b));
    const double t = rng.uniform(), offset = d * double(rng.uniform());
    Vec3d p;
    if (lift_onto_polygon(mesh, s.polygon, a + (b - a) * t + inward * offset, p)) {
      out = {{Vec3f(p), Vec3f(n), s.polygon}, Region::interior, true};
      return true;
    }
  }
  return false;
}

// The shortest text that reads back to the same value of its type.
template <typename T>
void write_number(std::ostream& os, T v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  os.write(buf, r.ptr - buf);
}

}  // namespace

namespace {
const EnumName<Region> kRegionNames[] = {
    {Region::interior, "interior"}, {Region::crease, "crease"}, {Region::boundary, "boundary"}};
static_assert(std::size(kRegionNames) == kRegions);
}  // namespace

const char* region_name(Region region) {
  return enum_name(kRegionNames, region);
}

std::vector<Region> classify_regions(const Mesh& mesh, const EdgeTable& edges,
                                     const std::vector<EdgeClass>& edge_class, double edge_dist,
                                     const std::vector<Vec3f>& points) {
  const EdgeGrid grid(mesh, edges, edge_class, edge_dist);
  std::vector<Region> out(points.size());
  tbb::parallel_for(size_t(0), points.size(),
                    [&](size_t i) { out[i] = grid.region(Vec3d(points[i])); });
  return out;
}

void check_sample_set_params(const SampleSetParams& p) {
  if (p.n < 1 || p.n > kMaxPoints)
    throw ParamError("n", " must be in [1, 1e9], got " + std::to_string(p.n));
  if (!(p.edge_dist > 0) || !std::isfinite(p.edge_dist))
    throw ParamError("edge_dist",
                     " must be a positive distance in scene units, got " + text(p.edge_dist));
  if (!(p.edge_fraction >= 0 && p.edge_fraction <= 1))
    throw ParamError("edge_fraction", " must be in [0, 1], got " + text(p.edge_fraction));
  check_partition_params(p.partition);
}

SampleSet make_sample_set(const Mesh& mesh, const SampleSetParams& params) {
  check_sample_set_params(params);
  const SurfaceArea area = surface_area(mesh);
  const EdgeTable edges = build_edge_table(mesh);
  const Partition partition = partition_polygons(mesh, edges, params.partition);
  const std::vector<EdgeClass>& cls = partition.edge_class;

  SampleSet set;
  set.area = area.total();
  std::vector<EdgeSide> sides;
  std::vector<double> cdf;
  for (uint32_t i = 0; i < edges.edges.size(); ++i) {
    set.connected_edges += cls[i] == EdgeClass::connected;
    set.crease_edges += cls[i] == EdgeClass::crease;
    set.boundary_edges += cls[i] == EdgeClass::boundary;
    if (cls[i] == EdgeClass::connected) continue;
    const Edge& e = edges.edges[i];
    const double len = length(vertex(mesh, e.v1) - vertex(mesh, e.v0));
    bool counted = false;
    for (uint32_t u = e.first; u < e.first + e.count; ++u) {
      const EdgeUse& use = edges.uses[u];
      if (!queryable(mesh, use.polygon)) continue;
      sides.push_back({i, use.polygon, use.forward});
      cdf.push_back((cdf.empty() ? 0 : cdf.back()) + len);
      if (!counted) set.edge_length += len, counted = true;
    }
  }

  size_t edge_n = size_t(std::llround(params.edge_fraction * double(params.n)));
  if (edge_n > 0 && sides.empty()) {
    set.warnings.push_back(
        "samples: the scene has no crease or boundary edge next to a non-emitting polygon at "
        "alpha " +
        text(params.partition.alpha_deg) + ": all " + std::to_string(params.n) +
        " points are stratified by area");
    edge_n = 0;
  }
  set.edge_points = edge_n;
  set.area_points = params.n - edge_n;
  set.points.resize(params.n);
  const double d = params.edge_dist;
  std::atomic<bool> failed{false};
  tbb::parallel_for(size_t(0), params.n, [&](size_t i) {
    if (i < set.area_points) {
      set.points[i] = area_point(mesh, area, i, set.area_points, params.seed);
    } else if (!edge_point(mesh, edges, sides, cdf, d, kEdgeStreams + (i - set.area_points),
                           params.seed, set.points[i])) {
      failed = true;
    }
  });
  if (failed)
    throw InputError(
        "samples: an edge point did not land inside its polygon in " + std::to_string(kEdgeTries) +
        " tries (self-intersecting polygons, or an edge_dist much wider than the polygons next to "
        "the edges?): use an edge_fraction of 0");

  std::vector<Vec3f> positions;
  positions.reserve(set.points.size());
  for (const SamplePoint& p : set.points) positions.push_back(p.query.position);
  const std::vector<Region> regions = classify_regions(mesh, edges, cls, d, positions);
  for (size_t i = 0; i < set.points.size(); ++i) {
    set.points[i].region = regions[i];
    ++set.region_points[size_t(regions[i])];
  }
  return set;
}

void write_sample_set_csv(std::ostream& os, const Mesh& mesh, const SampleSet& set) {
  os << "x,y,z,nx,ny,nz,face,region\n";
  for (const SamplePoint& s : set.points) {
    const Vec3d w = Vec3d(s.query.position) + mesh.offset;
    for (int c = 0; c < 3; ++c) write_number(os, w[c]), os << ',';
    for (int c = 0; c < 3; ++c) write_number(os, s.query.normal[c]), os << ',';
    os << s.query.polygon << ',' << region_name(s.region) << '\n';
  }
}

std::optional<Region> parse_region(const std::string& name) {
  return enum_value(kRegionNames, name);
}

std::vector<SamplePoint> read_sample_set_csv(const std::string& path, const Mesh& mesh) {
  CsvReader csv(path);
  const size_t x = csv.column("x"), y = csv.column("y"), z = csv.column("z");
  const size_t nx = csv.column("nx"), ny = csv.column("ny"), nz = csv.column("nz");
  const size_t face = csv.column("face"), region = csv.column("region");
  const long polygons = long(mesh.polygon_count());
  const auto fail = [&](const std::string& what) {
    throw InputError(located(path, csv.line(), what));
  };
  std::vector<SamplePoint> points;
  while (csv.next()) {
    SamplePoint s;
    const Vec3d w{csv.number(x), csv.number(y), csv.number(z)};  // braces: in order
    if (!within_range(w - mesh.offset, kSceneRange))
      fail(beyond_range("the position (x, y, z)", kSceneRange));
    s.query.position = Vec3f(w - mesh.offset);
    s.query.normal = Vec3f{float(csv.number(nx)), float(csv.number(ny)), float(csv.number(nz))};
    const double len = length(Vec3d(s.query.normal));
    if (!(len > 0) || !std::isfinite(len)) fail("the normal (nx, ny, nz) is zero or not finite");
    const long f = csv.integer(face);
    if (f < 0 || f >= polygons)
      fail("face " + std::to_string(f) + " is not a polygon of the scene (0.." +
           std::to_string(polygons - 1) + ")");
    if (mesh.degenerate[size_t(f)]) fail("face " + std::to_string(f) + " is a degenerate polygon");
    s.query.polygon = uint32_t(f);
    const std::optional<Region> r = parse_region(csv.text(region));
    if (!r)
      fail("column 'region': '" + csv.text(region) +
           "' is not a region (interior, crease or boundary)");
    s.region = *r;
    s.near_edge = false;
    points.push_back(s);
  }
  if (points.empty()) throw InputError(path + ": no sample rows");
  return points;
}

}  // namespace pmlab
