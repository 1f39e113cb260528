#include "scene/triangulate.h"

#include <cmath>
#include <cstddef>
#include <utility>

#include "scene/newell.h"

namespace pmlab {
namespace {

struct P2 {
  double x = 0, y = 0;
};

// Twice the signed area of (a, b, c): positive when counter-clockwise.
double orient(const P2& a, const P2& b, const P2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

bool same_position(const P2& a, const P2& b) {
  return a.x == b.x && a.y == b.y;
}

// p inside or on the counter-clockwise triangle (a, b, c). "On" counts, so
// that a diagonal never passes through a vertex.
bool inside_or_on(const P2& a, const P2& b, const P2& c, const P2& p) {
  return orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0;
}

bool strictly_inside(const P2& a, const P2& b, const P2& c, const P2& p) {
  return orient(a, b, p) > 0 && orient(b, c, p) > 0 && orient(c, a, p) > 0;
}

// Projects onto the coordinate plane that drops the normal's dominant axis,
// ordered so that the ring is counter-clockwise. Dropping an axis (rather
// than rotating into a basis) keeps axis-aligned input exact, so collinear
// and coincident vertices stay exactly so. The ring's first vertex becomes
// the origin so far-away polygons keep their precision.
std::vector<P2> project(const std::vector<Vec3d>& ring, const Vec3d& normal) {
  int k = 2;
  if (std::fabs(normal.x) > std::fabs(normal.y) && std::fabs(normal.x) > std::fabs(normal.z)) {
    k = 0;
  } else if (std::fabs(normal.y) > std::fabs(normal.z)) {
    k = 1;
  }
  // (i, j, k) cyclic makes the 2D orientation the k-th cross product component.
  int i = (k + 1) % 3, j = (k + 2) % 3;
  if (normal[k] < 0) std::swap(i, j);
  std::vector<P2> p(ring.size());
  const Vec3d origin = ring[0];
  for (size_t v = 0; v < ring.size(); ++v) {
    const Vec3d d = ring[v] - origin;
    p[v] = {d[i], d[j]};
  }
  // Guards against a normal that disagrees with the ring: the clipper needs
  // a counter-clockwise ring, and mirroring keeps the triangles' index order.
  double area2 = 0;
  for (size_t v = 0; v < p.size(); ++v) {
    const P2& a = p[v];
    const P2& b = p[(v + 1) % p.size()];
    area2 += a.x * b.y - a.y * b.x;
  }
  if (area2 < 0) {
    for (P2& q : p) q.x = -q.x;
  }
  return p;
}

// Shape quality of a 3D triangle in [0, ~1]: area over the sum of squared
// edge lengths, so slivers score near zero.
double quality(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const double sum = length_squared(b - a) + length_squared(c - b) + length_squared(a - c);
  return sum > 0 ? length(cross(b - a, c - a)) / sum : 0;
}

int triangulate_quad(const std::vector<P2>& p, const std::vector<Vec3d>& ring,
                     std::vector<std::array<uint32_t, 3>>& out) {
  // Split along 0-2 or 1-3, whichever keeps both triangles positive (right
  // for a concave quad); for a convex quad the shorter diagonal, which gives
  // the better triangles and the smaller crease on a non-planar quad.
  const double min02 = std::fmin(orient(p[0], p[1], p[2]), orient(p[0], p[2], p[3]));
  const double min13 = std::fmin(orient(p[1], p[2], p[3]), orient(p[1], p[3], p[0]));
  bool use02;
  if (min02 > 0 && min13 > 0) {
    use02 = length_squared(ring[2] - ring[0]) <= length_squared(ring[3] - ring[1]);
  } else {
    use02 = !(min13 > min02);
  }
  if (use02) {
    out.push_back({0, 1, 2});
    out.push_back({0, 2, 3});
  } else {
    out.push_back({1, 2, 3});
    out.push_back({1, 3, 0});
  }
  return 2;
}

// Ear clipping on a doubly linked ring. Each vertex keeps its kind and, when
// convex, the number of vertices blocking its ear, updated as ears go, so
// every step is O(n) and the whole run O(n^2). Only non-simple input can
// reach the fallback, which costs O(n^2) a step.
class EarClipper {
 public:
  EarClipper(const std::vector<P2>& p, const std::vector<Vec3d>& ring)
      : p_(p),
        ring_(ring),
        n_(p.size()),
        prev_(n_),
        next_(n_),
        alive_(n_, true),
        kind_(n_, Kind::kReflex),
        blockers_(n_, 0),
        remaining_(n_) {
    for (size_t v = 0; v < n_; ++v) {
      prev_[v] = static_cast<uint32_t>((v + n_ - 1) % n_);
      next_[v] = static_cast<uint32_t>((v + 1) % n_);
    }
    for (size_t v = 0; v < n_; ++v) classify(static_cast<uint32_t>(v));
  }

  void run(std::vector<std::array<uint32_t, 3>>& out) {
    // Exactly one vertex goes per step whatever the geometry, so this ends
    // with n - 2 triangles even for self-intersecting or non-finite input.
    while (remaining_ > 3) clip(pick(), out);
    uint32_t v = 0;
    while (!alive_[v]) ++v;
    out.push_back({prev_[v], v, next_[v]});
  }

 private:
  enum class Kind { kDegenerate, kConvex, kReflex };

  double turn(uint32_t v) const { return orient(p_[prev_[v]], p_[v], p_[next_[v]]); }

  // Whether vertex q blocks the ear at v. Vertices at the same position as a
  // corner of the ear do not: they are the other visits of a bridge edge,
  // which lie outside the ear's wedge in a weakly simple ring.
  bool blocks(uint32_t v, uint32_t q) const {
    const P2& a = p_[prev_[v]];
    const P2& b = p_[v];
    const P2& c = p_[next_[v]];
    const P2& x = p_[q];
    if (same_position(x, a) || same_position(x, b) || same_position(x, c)) return false;
    return inside_or_on(a, b, c, x);
  }

  int count_blockers(uint32_t v) const {
    const P2& a = p_[prev_[v]];
    const P2& b = p_[v];
    const P2& c = p_[next_[v]];
    const double x0 = std::fmin(a.x, std::fmin(b.x, c.x)), x1 = std::fmax(a.x, std::fmax(b.x, c.x));
    const double y0 = std::fmin(a.y, std::fmin(b.y, c.y)), y1 = std::fmax(a.y, std::fmax(b.y, c.y));
    int count = 0;
    for (uint32_t q = next_[next_[v]]; q != prev_[v]; q = next_[q]) {
      const P2& x = p_[q];
      if (x.x >= x0 && x.x <= x1 && x.y >= y0 && x.y <= y1) count += blocks(v, q);
    }
    return count;
  }

  void classify(uint32_t v) {
    const P2& a = p_[prev_[v]];
    const P2& b = p_[v];
    const P2& c = p_[next_[v]];
    const double t = orient(a, b, c);
    const double ab2 = (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y);
    const double bc2 = (c.x - b.x) * (c.x - b.x) + (c.y - b.y) * (c.y - b.y);
    // Collinear (sine of the turn below 1e-12) or a repeated position: the
    // triangle is empty, so clipping it costs nothing and removes clutter.
    if (t * t <= 1e-24 * ab2 * bc2) {
      kind_[v] = Kind::kDegenerate;
    } else if (t > 0) {
      kind_[v] = Kind::kConvex;
      blockers_[v] = count_blockers(v);
    } else {
      kind_[v] = Kind::kReflex;  // also NaN
    }
  }

  double ear_quality(uint32_t v) const {
    return quality(ring_[prev_[v]], ring_[v], ring_[next_[v]]);
  }

  uint32_t pick() const {
    uint32_t best = kNone;
    double best_q = -1;
    for (uint32_t v = 0; v < n_; ++v) {
      if (!alive_[v]) continue;
      if (kind_[v] == Kind::kDegenerate) return v;
      if (kind_[v] == Kind::kConvex && blockers_[v] == 0) {
        const double q = ear_quality(v);
        if (best == kNone || q > best_q) best = v, best_q = q;
      }
    }
    return best != kNone ? best : pick_fallback();
  }

  // No proper ear: the ring self-intersects or rounding made it look so.
  // Relax as far as needed to take the least harmful vertex.
  uint32_t pick_fallback() const {
    // 1. earcut's rule: only reflex vertices strictly inside block.
    uint32_t best = kNone;
    double best_q = -1;
    for (uint32_t v = 0; v < n_; ++v) {
      if (!alive_[v] || kind_[v] != Kind::kConvex) continue;
      bool blocked = false;
      const P2& a = p_[prev_[v]];
      const P2& c = p_[next_[v]];
      for (uint32_t q = next_[next_[v]]; q != prev_[v] && !blocked; q = next_[q]) {
        blocked = kind_[q] == Kind::kReflex && strictly_inside(a, p_[v], c, p_[q]);
      }
      if (blocked) continue;
      const double q = ear_quality(v);
      if (best == kNone || q > best_q) best = v, best_q = q;
    }
    if (best != kNone) return best;
    // 2. The convex vertex with the fewest blockers, then the largest area.
    double best_t = 0;
    for (uint32_t v = 0; v < n_; ++v) {
      if (!alive_[v] || kind_[v] != Kind::kConvex) continue;
      const double t = turn(v);
      if (best == kNone || blockers_[v] < blockers_[best] ||
          (blockers_[v] == blockers_[best] && t > best_t)) {
        best = v, best_t = t;
      }
    }
    if (best != kNone) return best;
    // 3. Nothing convex (inside-out or non-finite remainder): the largest turn.
    for (uint32_t v = 0; v < n_; ++v) {
      if (!alive_[v]) continue;
      const double t = turn(v);
      if (best == kNone || t > best_t) best = v, best_t = t;
    }
    return best;
  }

  void clip(uint32_t v, std::vector<std::array<uint32_t, 3>>& out) {
    const uint32_t a = prev_[v], c = next_[v];
    out.push_back({a, v, c});
    next_[a] = c;
    prev_[c] = a;
    alive_[v] = false;
    --remaining_;
    // v no longer blocks anyone; only a's and c's own ears changed shape.
    for (uint32_t u = next_[c]; u != a; u = next_[u]) {
      if (kind_[u] == Kind::kConvex && blocks(u, v)) --blockers_[u];
    }
    classify(a);
    classify(c);
  }

  static constexpr uint32_t kNone = ~uint32_t{0};

  const std::vector<P2>& p_;
  const std::vector<Vec3d>& ring_;
  size_t n_;
  std::vector<uint32_t> prev_, next_;
  std::vector<bool> alive_;
  std::vector<Kind> kind_;
  std::vector<int> blockers_;
  size_t remaining_;
};

}  // namespace

int triangulate(const std::vector<Vec3d>& ring, const Vec3d& normal,
                std::vector<std::array<uint32_t, 3>>& out) {
  const size_t n = ring.size();
  if (n < 3) return 0;
  if (n == 3) {
    out.push_back({0, 1, 2});
    return 1;
  }
  Vec3d nrm = normal;
  if (!(length_squared(nrm) > 0) || !isfinite(nrm)) nrm = newell(ring);
  if (!(length_squared(nrm) > 0) || !isfinite(nrm)) {
    // No plane to project onto: any valid index set will do.
    for (uint32_t i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
    return static_cast<int>(n - 2);
  }
  const std::vector<P2> p = project(ring, nrm);
  if (n == 4) return triangulate_quad(p, ring, out);
  EarClipper(p, ring).run(out);
  return static_cast<int>(n - 2);
}

}  // namespace pmlab
