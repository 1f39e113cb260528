#include "base/clipped_area.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One edge's share of the area of (polygon ∩ disc), the centre at the
// origin: the signed area of triangle (centre, A, B) ∩ disc is the triangle
// over the edge's chord in the disc plus the circular sectors over the parts
// before and after the chord. Positions s along the edge are measured from
// the foot F of the perpendicular from the centre, h the line's signed
// distance (cross(A, u), u the unit direction): a point is F + s u, so the
// chord is [-w, w] with w = sqrt(r^2 - h^2) whatever the edge's length (no
// difference of large positions), and for points P, Q at s1 < s2, cross(P, Q)
// = (s2 - s1) h and dot(P, Q) = h^2 + s1 s2: each sector's orientation is the
// triangle part's even when h is tiny, and a tangent edge (|h| = r) is a
// chord of length 0 that needs no special case.
struct EdgeSums {
  double twice_triangles = 0;  // twice the triangle parts' signed area
  double angle = 0;            // the sectors' signed angle
  bool chord = false;          // some edge runs through the open disc
};

void add_edge(double ax, double ay, double bx, double by, double r, EdgeSums& sums) {
  const double dx = bx - ax, dy = by - ay;
  const double len = std::sqrt(dx * dx + dy * dy);
  if (!(len > 0)) return;  // a zero-length edge bounds nothing
  const double ux = dx / len, uy = dy / len;
  const double h = ax * uy - ay * ux;
  const double sa = ax * ux + ay * uy, sb = bx * ux + by * uy;
  if (!(sb > sa)) return;   // shorter than the rounding of its own position
  double lo = sb, hi = sb;  // no chord: all of [sa, sb] is one sector
  const double ah = std::fabs(h);
  if (ah < r) {
    const double w = std::sqrt((r - ah) * (r + ah));  // (r-h)(r+h): no cancellation near tangency
    lo = std::clamp(-w, sa, sb);
    hi = std::clamp(w, sa, sb);
  }
  if (hi > lo) {
    sums.twice_triangles += (hi - lo) * h;
    sums.chord = true;
  }
  const bool before = lo > sa, after = sb > hi;
  if (before && after) {
    // Both sectors in one atan2 (the costly step): each lies off the chord,
    // so its dot product is at least r^2 > 0 and its angle's tangent finite;
    // with the chord's they make the angle the edge subtends, under pi, so
    // the tangent addition gives their sum exactly, sign included.
    const double t1 = (lo - sa) * h / (h * h + sa * lo), t2 = (sb - hi) * h / (h * h + hi * sb);
    sums.angle += std::atan2(t1 + t2, 1 - t1 * t2);
  } else if (before || after) {
    const double s1 = before ? sa : hi, s2 = before ? lo : sb;
    sums.angle += std::atan2((s2 - s1) * h, h * h + s1 * s2);
  }
}

// The triangle's plane cut of the ball, in units of r (so that only the
// triangle's size and distance relative to r, not their magnitudes, must stay
// in double's range: up to ~1e75 r), in a 2D frame of that plane with the
// centre's projection at the origin: the vertices relative to the centre (w),
// their 2D coordinates, and the disc's radius (at most 1). False when there
// is nothing to measure: non-finite input, r <= 0, a degenerate triangle, or
// a plane that misses the ball (or only touches it).
bool plane_disc(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& centre, double r,
                Vec3d* w, double* x, double* y, double& disc_r) {
  if (!(r > 0) || !std::isfinite(r) || !isfinite(a) || !isfinite(b) || !isfinite(c) ||
      !isfinite(centre))
    return false;
  const double inv_r = 1 / r;
  w[0] = (a - centre) * inv_r, w[1] = (b - centre) * inv_r, w[2] = (c - centre) * inv_r;
  // The normal from the two edges at the largest angle (the vertex opposite
  // the longest edge): for a sliver, the cross product of its two long, nearly
  // parallel edges would lose digits to cancellation.
  const double opposite[3] = {length_squared(w[2] - w[1]), length_squared(w[0] - w[2]),
                              length_squared(w[1] - w[0])};
  const int k = opposite[0] >= opposite[1] ? (opposite[0] >= opposite[2] ? 0 : 2)
                                           : (opposite[1] >= opposite[2] ? 1 : 2);
  const Vec3d e1 = w[(k + 1) % 3] - w[k], e2 = w[(k + 2) % 3] - w[k];
  const Vec3d normal = cross(e1, e2);
  const double normal_length = length(normal), e1_length = length(e1);
  if (!(normal_length > 0) || !std::isfinite(normal_length) || !(e1_length > 0)) return false;
  const Vec3d nh = normal / normal_length, t1 = e1 / e1_length, t2 = cross(nh, t1);
  const double d = std::fabs(dot(w[k], nh));
  if (!(d < 1)) return false;
  disc_r = std::sqrt((1 - d) * (1 + d));
  for (int i = 0; i < 3; ++i) {
    x[i] = dot(w[i], t1);
    y[i] = dot(w[i], t2);
  }
  return true;
}

// Sutherland-Hodgman against one slab plane: keeps sign * s <= h. Exactly, a
// line crosses a convex polygon at most twice (one vertex more out than in);
// even if rounding made the s values zigzag, n in gives at most
// k + 2 min(k, n - k) out (k kept): 4 from the triangle, 6 from those 4, so
// the callers' arrays of 8 always suffice.
size_t clip(const double* x, const double* y, const double* s, size_t count, double sign, double h,
            double* ox, double* oy, double* os) {
  size_t m = 0;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + 1 == count ? 0 : i + 1;
    const double si = sign * s[i], sj = sign * s[j];
    const bool in_i = si <= h, in_j = sj <= h;
    if (in_i) {
      ox[m] = x[i], oy[m] = y[i], os[m] = s[i];
      ++m;
    }
    if (in_i != in_j) {  // si and sj on either side of h: sj - si is not 0
      const double t = (h - si) / (sj - si);
      ox[m] = x[i] + t * (x[j] - x[i]), oy[m] = y[i] + t * (y[j] - y[i]), os[m] = sign * h;
      ++m;
    }
  }
  return m;
}

// The common cases that need no sector, for a polygon with no vertex in the
// disc: `disc` (pi r^2) when every edge's line passes at least r from the
// centre with the centre on the polygon's side (the disc is inside: true of
// any closed polygon), 0 when an edge line of a triangle has the disc wholly
// on its far side, -1 otherwise (the full sum decides). Only a triangle is
// ruled out by one edge: a clipped polygon's rounding may leave a short
// zigzag edge whose line points anywhere, and its side would decide wrongly.
double without_sectors(const double* x, const double* y, size_t count, double cx, double cy,
                       double r2, double orientation, double disc) {
  bool inside = true;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + 1 == count ? 0 : i + 1;
    const double ax = x[i] - cx, ay = y[i] - cy, dx = x[j] - x[i], dy = y[j] - y[i];
    const double len2 = dx * dx + dy * dy;
    if (len2 == 0) continue;
    const double c = orientation * (ax * dy - ay * dx);  // |c| / len: the line's distance
    if (c * c < r2 * len2) {
      inside = false;  // the line runs through the disc
    } else if (c < 0) {
      if (count == 3) return 0;
      inside = false;
    }
  }
  return inside ? disc : -1;
}

}  // namespace

double convex_polygon_disc_area(const double* x, const double* y, size_t count, double cx,
                                double cy, double r) {
  if (count < 3 || !(r > 0) || !std::isfinite(r) || !std::isfinite(cx) || !std::isfinite(cy))
    return 0;
  for (size_t i = 0; i < count; ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return 0;
  // The polygon's own area, about its first vertex (not the centre, which
  // may be far away): the bound of the guard below, and the whole answer when
  // every vertex is in the disc (a convex polygon then lies in it).
  double twice_polygon = 0;
  bool all_in = true, none_in = true;
  const double r2 = r * r;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + 1 == count ? 0 : i + 1;
    twice_polygon += (x[i] - x[0]) * (y[j] - y[0]) - (x[j] - x[0]) * (y[i] - y[0]);
    const double px = x[i] - cx, py = y[i] - cy, d2 = px * px + py * py;
    all_in = all_in && d2 <= r2;
    none_in = none_in && !(d2 < r2);
  }
  const double polygon = 0.5 * std::fabs(twice_polygon);
  if (!(polygon > 0)) return 0;
  if (all_in) return polygon;
  const double disc = kPi * r2;
  if (none_in) {
    const double area = without_sectors(x, y, count, cx, cy, r2, twice_polygon > 0 ? 1 : -1, disc);
    if (area >= 0) return std::min(area, polygon);
  }
  EdgeSums sums;
  for (size_t i = 0; i < count; ++i) {
    const size_t j = i + 1 == count ? 0 : i + 1;
    add_edge(x[i] - cx, y[i] - cy, x[j] - cx, y[j] - cy, r, sums);
  }
  // No edge in the disc: the disc is inside the polygon (the sectors wind
  // once around the centre, 2 pi) or outside it (0). Rounding the winding
  // makes a disc touching an edge from inside or outside exact.
  const double sum = sums.chord ? 0.5 * std::fabs(sums.twice_triangles + r * r * sums.angle)
                                : (std::fabs(sums.angle) > kPi ? disc : 0);
  // The sum is exact up to rounding; the clamp to [0, min(polygon, pi r^2)]
  // only guards against rounding past those bounds (and against an overflow
  // NaN for coordinates near the double range), it corrects nothing else.
  const double area = std::min({sum, polygon, disc});
  return area >= 0 ? area : 0;
}

double triangle_ball_area(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& centre,
                          double r) {
  Vec3d w[3];
  double x[3], y[3], disc_r;
  if (!plane_disc(a, b, c, centre, r, w, x, y, disc_r)) return 0;
  return r * r * convex_polygon_disc_area(x, y, 3, 0, 0, disc_r);
}

double triangle_ball_slab_area(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& centre,
                               double r, const Vec3d& n, double h) {
  if (!(h >= 0)) return 0;  // h < 0 or NaN
  if (h == std::numeric_limits<double>::infinity()) return triangle_ball_area(a, b, c, centre, r);
  if (!isfinite(n)) return 0;
  Vec3d w[3];
  double x[8], y[8], s[8], disc_r;
  if (!plane_disc(a, b, c, centre, r, w, x, y, disc_r)) return 0;
  const double hr = h / r;  // in units of r, as w
  double s_min = 0, s_max = 0, extent = 0;
  for (int i = 0; i < 3; ++i) {
    s[i] = dot(n, w[i]);
    s_min = i == 0 ? s[i] : std::min(s_min, s[i]);
    s_max = i == 0 ? s[i] : std::max(s_max, s[i]);
    extent = std::max(extent, length(w[i]));
  }
  // Parallel to the slab: the spread of s is what rounding of the dot
  // products leaves (1e-13 of the vertices' distance from the centre), and
  // clipping on it would cut where rounding says. All or nothing.
  size_t count = 3;
  if (s_max - s_min <= 1e-13 * extent) {
    if (!(std::fabs(0.5 * (s_min + s_max)) <= hr)) return 0;
  } else if (s_min > hr || s_max < -hr) {
    return 0;
  } else if (s_max > hr || s_min < -hr) {
    double x1[8], y1[8], s1[8];
    const size_t m = clip(x, y, s, 3, 1, hr, x1, y1, s1);  // s <= h: at most 4 vertices
    count = clip(x1, y1, s1, m, -1, hr, x, y, s);          // s >= -h: at most 5
  }
  return r * r * convex_polygon_disc_area(x, y, count, 0, 0, disc_r);
}

}  // namespace pmlab
