#include "scene/edge_overlaps.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pmlab {

namespace {

struct Segment {
  Vec3d a, b;  // v0, v1 in the mesh frame
  double length;
  uint32_t edge, polygon;
  bool forward;  // the polygon walks a -> b
};

struct CellEntry {
  uint64_t cell;
  uint32_t segment;
  bool operator<(const CellEntry& o) const {
    return cell < o.cell || (cell == o.cell && segment < o.segment);
  }
};

// The overlap test of the header, the shorter segment against the longer's line.
bool overlap(const Segment& s1, const Segment& s2, double tolerance) {
  const Segment& lo = s1.length >= s2.length ? s1 : s2;  // the longer defines the line
  const Segment& sh = s1.length >= s2.length ? s2 : s1;
  const Vec3d d = (lo.b - lo.a) / lo.length;
  const double tol2 = tolerance * tolerance;
  double t[2];
  const Vec3d* ends[2] = {&sh.a, &sh.b};
  for (int k = 0; k < 2; ++k) {
    const Vec3d r = *ends[k] - lo.a;
    t[k] = dot(r, d);
    if (length_squared(r - d * t[k]) > tol2) return false;
  }
  const double from = std::max(0.0, std::min(t[0], t[1]));
  const double to = std::min(lo.length, std::max(t[0], t[1]));
  return to - from > tolerance;
}

// A uniform grid of cubes of side `cell` from `origin`; indices of 21 bits.
struct Grid {
  Vec3d origin;
  double cell;

  int64_t index(double v, int axis) const { return int64_t(std::floor((v - origin[axis]) / cell)); }
  static uint64_t key(int64_t x, int64_t y, int64_t z) {
    return uint64_t(x) << 42 | uint64_t(y) << 21 | uint64_t(z);
  }

  // Calls f(key) for the cells the segment a-b passes through, in order
  // (Amanatides and Woo's traversal). It takes exactly as many steps as the
  // end cell is away from the start cell, each along an axis with steps
  // left, so rounding cannot make it overrun or stop short.
  template <typename F>
  void traverse(const Vec3d& a, const Vec3d& b, F f) const {
    int64_t i[3], left[3], step[3];
    double next[3], delta[3];
    for (int k = 0; k < 3; ++k) {
      i[k] = index(a[k], k);
      const int64_t end = index(b[k], k);
      step[k] = end > i[k] ? 1 : -1;
      left[k] = std::abs(end - i[k]);
      const double d = std::fabs(b[k] - a[k]) / cell;  // cells crossed per unit parameter
      const double p = (a[k] - origin[k]) / cell - double(i[k]);  // position in the cell, [0, 1)
      delta[k] = d > 0 ? 1 / d : INFINITY;
      next[k] = d > 0 ? (step[k] > 0 ? 1 - p : p) / d : INFINITY;
    }
    f(key(i[0], i[1], i[2]));
    while (left[0] + left[1] + left[2] > 0) {
      int k = -1;
      for (int c = 0; c < 3; ++c)
        if (left[c] > 0 && (k < 0 || next[c] < next[k])) k = c;
      i[k] += step[k], next[k] += delta[k], --left[k];
      f(key(i[0], i[1], i[2]));
    }
  }
};

}  // namespace

std::vector<EdgeOverlap> find_edge_overlaps(const Mesh& mesh, const EdgeTable& edges,
                                            double tolerance) {
  std::vector<EdgeOverlap> result;
  if (!(tolerance > 0)) return result;

  // Only a segment longer than the tolerance can overlap another by more.
  std::vector<Segment> segs;
  for (uint32_t e = 0; e < edges.edges.size(); ++e) {
    const Edge& edge = edges.edges[e];
    if (edge.count != 1) continue;
    Segment s;
    s.a = Vec3d(mesh.positions[edge.v0]);
    s.b = Vec3d(mesh.positions[edge.v1]);
    s.length = length(s.b - s.a);
    s.edge = e;
    s.polygon = edges.uses[edge.first].polygon;
    s.forward = edges.uses[edge.first].forward;
    if (s.length > tolerance) segs.push_back(s);
  }
  if (segs.size() < 2) return result;

  // Where two segments overlap, the overlap starts at an end of one of them
  // that lies within `tolerance` of the other segment (if it is an end of
  // the shorter one, the test says so; if an end of the longer one, the
  // point of the shorter one beside it is within `tolerance` of the longer's
  // line). So every segment is filed under the grid cells it passes
  // through, and every segment end looks in the cells that a cube of
  // half-side `tolerance` around it touches. Thin cells (a quarter of the
  // mean segment, at least twice the tolerance) keep parallel strips a few
  // millimetres apart, as in mouldings, in different cells, while a segment
  // is filed under about five cells on average.
  Vec3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  double total = 0;
  for (const Segment& s : segs) {
    lo = min(lo, min(s.a, s.b)), hi = max(hi, max(s.a, s.b));
    total += s.length;
  }
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  Grid grid;
  // At most 2^20 cells per axis, so that indices fit in 21 bits.
  grid.cell = std::max({2 * tolerance, std::ldexp(extent, -20), total / double(segs.size()) / 4});
  grid.origin = lo - Vec3d(grid.cell, grid.cell, grid.cell);

  std::vector<CellEntry> entries;
  entries.reserve(segs.size() * 6);
  for (uint32_t i = 0; i < segs.size(); ++i)
    grid.traverse(segs[i].a, segs[i].b, [&](uint64_t cell) { entries.push_back({cell, i}); });
  tbb::parallel_sort(entries.begin(), entries.end());

  struct Scratch {
    std::vector<uint32_t> seen;  // seen[j] == i: the pair (i, j) was tested
    std::vector<EdgeOverlap> found;
  };
  tbb::enumerable_thread_specific<Scratch> scratch([&] {
    return Scratch{std::vector<uint32_t>(segs.size(), UINT32_MAX), {}};
  });
  const double r = tolerance * (1 + 1e-9);  // the cube's half-side, a hair above the tolerance
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(segs.size())), [&](const auto& range) {
    Scratch& sc = scratch.local();
    for (uint32_t i = range.begin(); i != range.end(); ++i) {
      const Segment& s1 = segs[i];
      for (const Vec3d* p : {&s1.a, &s1.b}) {
        int64_t from[3], to[3];
        for (int k = 0; k < 3; ++k) {
          from[k] = grid.index((*p)[k] - r, k);
          to[k] = grid.index((*p)[k] + r, k);
        }
        for (int64_t x = from[0]; x <= to[0]; ++x)
          for (int64_t y = from[1]; y <= to[1]; ++y)
            for (int64_t z = from[2]; z <= to[2]; ++z) {
              const uint64_t cell = Grid::key(x, y, z);
              auto it = std::lower_bound(entries.begin(), entries.end(), CellEntry{cell, 0});
              for (; it != entries.end() && it->cell == cell; ++it) {
                const uint32_t j = it->segment;
                if (j == i || sc.seen[j] == i) continue;
                sc.seen[j] = i;
                const Segment& s2 = segs[j];
                if (s1.polygon == s2.polygon || !overlap(s1, s2, tolerance)) continue;
                const Vec3d w1 = s1.forward ? s1.b - s1.a : s1.a - s1.b;
                const Vec3d w2 = s2.forward ? s2.b - s2.a : s2.a - s2.b;
                sc.found.push_back(
                    {std::min(s1.edge, s2.edge), std::max(s1.edge, s2.edge), dot(w1, w2) > 0});
              }
            }
      }
    }
  });
  for (const Scratch& sc : scratch) result.insert(result.end(), sc.found.begin(), sc.found.end());

  // A pair is usually found from both sides: sort and keep one.
  auto key = [](const EdgeOverlap& o) { return uint64_t(o.edge_a) << 32 | o.edge_b; };
  std::sort(result.begin(), result.end(),
            [&](const EdgeOverlap& x, const EdgeOverlap& y) { return key(x) < key(y); });
  result.erase(
      std::unique(result.begin(), result.end(),
                  [&](const EdgeOverlap& x, const EdgeOverlap& y) { return key(x) == key(y); }),
      result.end());
  return result;
}

}  // namespace pmlab
