// A uniform grid of our own, the structure SPPM-style photon gathering uses
// (pbrt-v3's SPPM hashes its visible points into one; here the photons):
// the points sorted by cell with a counting sort into one array (CSR: cell
// c's points are slots start[c] .. start[c + 1] - 1, each slot its position
// and its input row).
//
// Cell edge. With n points in a bounding box of extents e_x, e_y, e_z, the
// cell edge h is `cell` times the radius r of a ball holding `kexp` points at
// the cloud's mean density, the box's volume taken with every extent at least
// one cell edge (a flat or thin cloud counts as one cell thick, so a planar
// photon map gets cells sized to its surface density):
//   (4/3) pi r^3 n / V = kexp,  V = max(e_x, h) max(e_y, h) max(e_z, h),  h = cell r,
// solved for h by bisection (the left side decreases in h). Every axis gets
// ceil(e / h) cells (at least 1). The table is dense over the box, so its
// size is capped: at most 8 n + 64 cells (32 bytes of offsets a point at
// worst); a larger count (cell well below 1, or a degenerate extent) makes h
// grow until the count fits.
//
// k nearest: rings of cells (Chebyshev distance R = 0, 1, 2, ... from the
// query's cell, clamped into the grid for queries outside it), the k best in
// a bounded max-heap. A cell, a row or a plane of a ring is skipped when its
// box is farther than the heap's bound. Exact stopping rule: after ring R,
// every point not yet seen lies in a cell outside the (2R + 1)^3 block, so in
// one of the (up to six) slabs of the grid's box beyond the block's faces;
// the search stops when the heap is full and its farthest is no farther than
// the nearest of those slabs, when that slab is beyond the radius cap, or
// when the block covers the grid. Box distances are lowered by a margin
// larger than the rounding of cell assignment and of float distances, so a
// bound never exceeds a distance the interface would compute.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/shortest_text.h"
#include "indexes/knn_heap.h"

namespace pmlab {

namespace {

// A distance squared lower bound is scaled by this: the float distance of a
// point (four roundings) is at least its exact one times (1 - 1e-6).
constexpr double kRoundDown = 1 - 1e-6;

// The cell edge h solving (4/3) pi (h / cell)^3 n / V(h) = kexp (see above).
double cell_edge(const double e[3], size_t n, double cell, double kexp) {
  const double emax = std::max({e[0], e[1], e[2]});
  if (!(emax > 0) || !std::isfinite(emax)) return 1;  // one point, or all in one place
  const double c = cell * cell * cell * 3 * kexp / (4 * M_PI * double(n));
  // g(h) = log(c V(h) / h^3): non-increasing in h, 0 at the answer.
  auto g = [&](double h) {
    double v = std::log(c);
    for (int a = 0; a < 3; ++a) v += std::log(std::max(e[a], h)) - std::log(h);
    return v;
  };
  if (g(emax) >= 0) return emax;  // the ball holds more than the cloud: one cell
  double lo = emax * 1e-30, hi = emax;
  for (int i = 0; i < 200 && hi > lo * (1 + 1e-12); ++i) {
    const double mid = std::sqrt(lo * hi);
    (g(mid) > 0 ? lo : hi) = mid;
  }
  return hi;
}

// A slot: position and input row together (one 16-byte load per point).
struct Slot {
  float x, y, z;
  uint32_t id;
};

class GridIndex final : public PointIndex {
 public:
  GridIndex(double cell, double kexp) : cell_(cell), kexp_(kexp) {}

  void build(const Vec3f* points, size_t n) override;
  void knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
           QueryStats& stats) const override;
  void radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
              QueryStats& stats) const override;

  std::vector<uint32_t> order() const override {
    std::vector<uint32_t> ids(slots_.size());
    for (size_t i = 0; i < slots_.size(); ++i) ids[i] = slots_[i].id;
    return ids;
  }
  size_t memory_bytes() const override {
    return slots_.capacity() * sizeof(Slot) + start_.capacity() * sizeof(uint32_t);
  }
  std::string name() const override { return "grid"; }
  std::string spec() const override {
    return "grid:cell=" + shortest_text(cell_) + ",kexp=" + shortest_text(kexp_);
  }

 private:
  // The cell of coordinate v on axis a, clamped into the grid (NaN: 0).
  int64_t cell_of(int a, double v) const {
    const double t = (v - lo_[a]) * inv_h_;
    if (!(t > 0)) return 0;
    return t >= double(dims_[a] - 1) ? dims_[a] - 1 : int64_t(t);
  }
  // A lower bound on the squared distance along axis a from q_a to the
  // points of cells i0..i1 (the cells' span within the points' box).
  double gap2(int a, double qa, int64_t i0, int64_t i1) const {
    const double lo = i0 == 0 ? box_lo_[a] : lo_[a] + double(i0) * h_;
    const double hi = i1 == dims_[a] - 1 ? box_hi_[a] : lo_[a] + double(i1 + 1) * h_;
    const double g = std::max({0.0, lo - qa, qa - hi}) - slack_;
    return g > 0 ? g * g * kRoundDown : 0;
  }
  void scan(int64_t cell, const Vec3f& q, KnnHeap& heap, uint64_t& distances) const {
    const uint32_t b = start_[size_t(cell)], e = start_[size_t(cell) + 1];
    distances += e - b;
    for (uint32_t s = b; s < e; ++s) {
      const Slot& p = slots_[s];
      const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
      heap.push(p.id, dx * dx + dy * dy + dz * dz);
    }
  }

  double cell_, kexp_;
  size_t n_ = 0;
  double lo_[3] = {0, 0, 0};  // the grid's origin: the points' box corner
  double box_lo_[3] = {0, 0, 0}, box_hi_[3] = {0, 0, 0};
  double h_ = 1, inv_h_ = 1;
  double slack_ = 0;  // covers the rounding of cell assignment
  int64_t dims_[3] = {1, 1, 1};
  std::vector<uint32_t> start_;  // cells + 1 offsets into slots_
  std::vector<Slot> slots_;      // in cell order
};

void GridIndex::build(const Vec3f* points, size_t n) {
  n_ = n;
  slots_.clear();
  slots_.shrink_to_fit();
  start_.clear();
  start_.shrink_to_fit();
  for (int a = 0; a < 3; ++a) dims_[a] = 1;
  if (n == 0) return;
  // Ids, offsets and cell numbers are 32-bit (the cap below keeps the cell
  // count under 2^32 too).
  if (n > size_t(UINT32_MAX) / 16) {
    n_ = 0;
    throw InputError("grid: at most " + std::to_string(UINT32_MAX / 16) + " points, got " +
                     std::to_string(n));
  }
  for (int a = 0; a < 3; ++a) box_lo_[a] = box_hi_[a] = points[0][a];
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      box_lo_[a] = std::min(box_lo_[a], double(points[i][a]));
      box_hi_[a] = std::max(box_hi_[a], double(points[i][a]));
    }
  double e[3];
  for (int a = 0; a < 3; ++a) lo_[a] = box_lo_[a], e[a] = box_hi_[a] - box_lo_[a];
  h_ = cell_edge(e, n, cell_, kexp_);
  // The cap: h grows until the dense table fits (non-finite extents: one cell).
  const double cap = 8 * double(n) + 64;
  for (;;) {
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::ceil(e[a] / h_));
    if (cells <= cap || !std::isfinite(cells)) {
      if (!std::isfinite(cells)) h_ = INFINITY;
      break;
    }
    h_ *= std::max(1.001, std::cbrt(cells / cap));
  }
  inv_h_ = std::isfinite(h_) ? 1 / h_ : 0;
  double scale = h_;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = std::isfinite(h_) ? int64_t(std::max(1.0, std::ceil(e[a] / h_))) : 1;
    scale = std::max({scale, std::fabs(box_lo_[a]), std::fabs(box_hi_[a])});
  }
  slack_ = std::isfinite(scale) ? 1e-9 * scale : 0;
  const size_t cells = size_t(dims_[0] * dims_[1] * dims_[2]);

  // Counting sort by cell: count, prefix sums, scatter in input order (so a
  // cell's points keep their input order: the build is deterministic).
  std::vector<uint32_t> cell_of_point(n);
  start_.assign(cells + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = points[i];
    const size_t c =
        size_t((cell_of(2, p.z) * dims_[1] + cell_of(1, p.y)) * dims_[0] + cell_of(0, p.x));
    cell_of_point[i] = uint32_t(c);
    ++start_[c + 1];
  }
  for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  std::vector<uint32_t> next(start_.begin(), start_.end() - 1);
  slots_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = points[i];
    slots_[next[cell_of_point[i]]++] = {p.x, p.y, p.z, uint32_t(i)};
  }
}

void GridIndex::knn(const Vec3f& q, size_t k, float r2max, std::vector<Neighbor>& out,
                    QueryStats& stats) const {
  stats.queries += 1;
  k = std::min(k, n_);
  KnnHeap heap(k, r2max, out);
  if (k == 0 || !(r2max >= 0)) return;  // NaN finds nothing
  uint64_t visited = 0, distances = 0;
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
    // No cell to start from: every point, as the oracle does.
    for (int64_t c = 0; c < dims_[0] * dims_[1] * dims_[2]; ++c) scan(c, q, heap, distances);
    stats.nodes_visited += uint64_t(dims_[0] * dims_[1] * dims_[2]);
    stats.distances += distances;
    return;
  }
  const double qd[3] = {q.x, q.y, q.z};
  const int64_t c[3] = {cell_of(0, qd[0]), cell_of(1, qd[1]), cell_of(2, qd[2])};
  // The ring at which the block covers the grid.
  int64_t last = 0;
  for (int a = 0; a < 3; ++a) last = std::max({last, c[a], dims_[a] - 1 - c[a]});
  // Per axis, the squared gap from q to the whole grid: the slabs' other axes.
  double whole[3];
  for (int a = 0; a < 3; ++a) whole[a] = gap2(a, qd[a], 0, dims_[a] - 1);

  for (int64_t R = 0;; ++R) {
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = std::max<int64_t>(0, c[a] - R);
    for (int a = 0; a < 3; ++a) hi[a] = std::min<int64_t>(dims_[a] - 1, c[a] + R);
    // The shell: cells of the block at Chebyshev distance exactly R.
    for (int64_t z = lo[2]; z <= hi[2]; ++z) {
      const double gz = gap2(2, qd[2], z, z);
      if (gz > heap.bound()) continue;
      const bool z_face = z == c[2] - R || z == c[2] + R;
      for (int64_t y = lo[1]; y <= hi[1]; ++y) {
        const double gy = gz + gap2(1, qd[1], y, y);
        if (gy > heap.bound()) continue;
        const int64_t row = (z * dims_[1] + y) * dims_[0];
        if (z_face || y == c[1] - R || y == c[1] + R) {
          for (int64_t x = lo[0]; x <= hi[0]; ++x)
            if (gy + gap2(0, qd[0], x, x) <= heap.bound())
              ++visited, scan(row + x, q, heap, distances);
        } else {
          if (c[0] - R >= 0 && gy + gap2(0, qd[0], c[0] - R, c[0] - R) <= heap.bound())
            ++visited, scan(row + c[0] - R, q, heap, distances);
          if (R > 0 && c[0] + R < dims_[0] &&
              gy + gap2(0, qd[0], c[0] + R, c[0] + R) <= heap.bound())
            ++visited, scan(row + c[0] + R, q, heap, distances);
        }
      }
    }
    if (R >= last) break;  // the block covers the grid
    // The nearest slab of unvisited cells: below or above the block on one axis.
    double unseen = INFINITY;
    for (int a = 0; a < 3; ++a) {
      const double others = whole[0] + whole[1] + whole[2] - whole[a];
      if (lo[a] > 0) unseen = std::min(unseen, others + gap2(a, qd[a], 0, lo[a] - 1));
      if (hi[a] < dims_[a] - 1)
        unseen = std::min(unseen, others + gap2(a, qd[a], hi[a] + 1, dims_[a] - 1));
    }
    if (unseen > heap.bound() || (heap.size() == k && heap.bound() <= unseen)) break;
  }
  stats.nodes_visited += visited;
  stats.distances += distances;
}

void GridIndex::radius(const Vec3f& q, float r2max, std::vector<Neighbor>& out,
                       QueryStats& stats) const {
  out.clear();
  stats.queries += 1;
  if (n_ == 0 || !(r2max >= 0)) return;
  uint64_t visited = 0, distances = 0;
  auto take = [&](int64_t cell) {
    ++visited;
    const uint32_t b = start_[size_t(cell)], e = start_[size_t(cell) + 1];
    distances += e - b;
    for (uint32_t s = b; s < e; ++s) {
      const Slot& p = slots_[s];
      const float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
      const float d2 = dx * dx + dy * dy + dz * dz;
      if (d2 <= r2max) out.push_back({p.id, d2});
    }
  };
  const double qd[3] = {q.x, q.y, q.z};
  const bool finite = std::isfinite(qd[0]) && std::isfinite(qd[1]) && std::isfinite(qd[2]);
  // The cells overlapping the ball's box (every cell for a non-finite query
  // or radius); within it, cells whose box misses the ball are skipped.
  const double r = std::sqrt(double(r2max)) * (1 + 1e-6) + slack_;
  int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = finite ? cell_of(a, qd[a] - r) : 0;
    hi[a] = finite ? cell_of(a, qd[a] + r) : dims_[a] - 1;
  }
  for (int64_t z = lo[2]; z <= hi[2]; ++z) {
    const double gz = finite ? gap2(2, qd[2], z, z) : 0;
    if (gz > r2max) continue;
    for (int64_t y = lo[1]; y <= hi[1]; ++y) {
      const double gy = gz + (finite ? gap2(1, qd[1], y, y) : 0);
      if (gy > r2max) continue;
      const int64_t row = (z * dims_[1] + y) * dims_[0];
      for (int64_t x = lo[0]; x <= hi[0]; ++x)
        if (!finite || gy + gap2(0, qd[0], x, x) <= r2max) take(row + x);
    }
  }
  stats.nodes_visited += visited;
  stats.distances += distances;
}

}  // namespace

std::unique_ptr<PointIndex> make_grid(SpecReader& params) {
  // 0.7: the fastest of 0.5 ... 1.3 at k = 50 and at k = 500 on 1e6 uniform
  // points (cells of about 5 points; docs/indexes.md).
  const double cell = params.number(
      "cell", 0.7,
      "cell edge in units of the radius expected to hold kexp points (uniform density)");
  const double kexp =
      params.number("kexp", 50, "points the expected radius holds, at the cloud's mean density");
  if (!(cell > 0) || !std::isfinite(cell))
    throw UsageError("grid: cell = " + std::to_string(cell) + ": must be a positive number");
  if (!(kexp > 0) || !std::isfinite(kexp))
    throw UsageError("grid: kexp = " + std::to_string(kexp) + ": must be a positive number");
  return std::make_unique<GridIndex>(cell, kexp);
}

}  // namespace pmlab
