// base/clipped_area.h: closed forms to 1e-9 relative (the disc inside the
// triangle, the triangle inside the disc, a half-plane, a vertex's wedge, a
// circular segment, a disc cut to a strip by the slab); Monte Carlo areas on
// hard cases (tangent edges, a vertex on the circle, slivers, r far larger
// and far smaller than the triangle, the centre off the plane, arbitrary
// slab normals) within 5 binomial standard errors; invariance under vertex
// order, winding, translation and scale; degenerate and non-finite input.
#include "base/clipped_area.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "base/rng.h"

namespace pmlab {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Uniform in [0, 1) with 53 random bits (Rng::uniform's 24 are too coarse
// for the slivers' 1e-6 widths).
double uniform53(Rng& rng) {
  const uint64_t hi = rng.next_u32(), lo = rng.next_u32();
  return double((hi << 21) ^ (lo >> 11)) * 0x1p-53;
}

// A fixed, non-axis-aligned orthonormal frame: the 2D constructions below are
// placed in 3D through it, so that no test relies on axis-aligned arithmetic.
struct Frame {
  Vec3d origin, e1, e2, e3;
  Vec3d at(double u, double v, double w = 0) const { return origin + e1 * u + e2 * v + e3 * w; }
};

Frame tilted_frame(const Vec3d& origin = {0.3, -1.7, 2.2}) {
  const Vec3d axis = normalize(Vec3d(0.36, -0.48, 0.8));
  const Vec3d e1 = normalize(cross(axis, Vec3d(0.6, 0.7, -0.2)));
  return {origin, e1, cross(axis, e1), axis};
}

double triangle_area(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return 0.5 * length(cross(b - a, c - a));
}

// Circle of radius r about the origin ∩ the strip y1 <= y <= y2: F(y2) - F(y1),
// F(y) the area of the disc below height y.
double disc_strip_area(double r, double y1, double y2) {
  const auto below = [r](double y) {
    y = std::clamp(y, -r, r);
    return y * std::sqrt(r * r - y * y) + r * r * std::asin(y / r) + 0.5 * kPi * r * r;
  };
  return below(y2) - below(y1);
}

// The circular segment cut off by a chord at distance d (0 <= d <= r), as
// (r^2 / 2)(phi - sin phi) with phi = 2 atan2(w, d) the chord's angle and
// phi - sin phi from its series when small: the textbook
// r^2 acos(d/r) - d sqrt(r^2 - d^2) loses ~1e-9 of a thin segment's area to
// acos's conditioning near 1, more than the error it would be checking.
double segment_area(double r, double d) {
  const double w = std::sqrt((r - d) * (r + d));
  const double phi = 2 * std::atan2(w, d);
  double excess = 0;  // phi - sin phi
  if (phi > 0.5) {
    excess = phi - std::sin(phi);
  } else {
    double term = phi * phi * phi / 6;
    for (int k = 1; k < 12; ++k) {
      excess += term;
      term *= -phi * phi / ((2 * k + 2) * (2 * k + 3));
    }
  }
  return 0.5 * r * r * excess;
}

void expect_relative(double got, double want, double tolerance = 1e-9) {
  EXPECT_NEAR(got, want, tolerance * std::fabs(want)) << "relative error " << (got - want) / want;
}

// Where the closed form is 0 there is no relative error: rounding is
// measured against the disc's area instead.
void expect_relative_or_tiny(double got, double want, double r) {
  if (want == 0)
    EXPECT_NEAR(got, 0, 1e-15 * kPi * r * r);
  else
    expect_relative(got, want);
}

struct Case {
  Vec3d a, b, c, centre;
  double r;
  Vec3d n = {0, 0, 1};
  double h = kInf;
};

double area_of(const Case& k) {
  return k.h == kInf ? triangle_ball_area(k.a, k.b, k.c, k.centre, k.r)
                     : triangle_ball_slab_area(k.a, k.b, k.c, k.centre, k.r, k.n, k.h);
}

// Monte Carlo area of triangle ∩ ball ∩ slab, independent of the code under
// test: uniform points in the rectangle (in the triangle's plane, aligned
// with its longest edge so that slivers fill it) that bounds both the
// triangle and the plane's disc, each tested in 3D against the ball and the
// slab and in 2D against the triangle. Checks the exact area within 5
// standard errors of the binomial count (from the exact area's probability)
// plus one sample's worth for boundaries hit by rounding.
void expect_monte_carlo(const Case& k, size_t samples, uint64_t seed) {
  const double exact = area_of(k);
  const Vec3d* v[3] = {&k.a, &k.b, &k.c};
  int longest = 0;
  for (int i = 1; i < 3; ++i)
    if (length_squared(*v[(i + 1) % 3] - *v[i]) >
        length_squared(*v[(longest + 1) % 3] - *v[longest]))
      longest = i;
  const Vec3d o = *v[longest];
  const Vec3d e1 = normalize(*v[(longest + 1) % 3] - o);
  const Vec3d nh = normalize(cross(k.b - k.a, k.c - k.a));
  const Vec3d e2 = cross(nh, e1);
  double px[3], py[3];
  for (int i = 0; i < 3; ++i) px[i] = dot(*v[i] - o, e1), py[i] = dot(*v[i] - o, e2);
  const double d = dot(k.centre - o, nh);
  if (std::fabs(d) >= k.r) {
    EXPECT_EQ(exact, 0);
    return;
  }
  const double rd = std::sqrt(k.r * k.r - d * d);
  const double cu = dot(k.centre - o, e1), cv = dot(k.centre - o, e2);
  const double u0 = std::max(std::min({px[0], px[1], px[2]}), cu - rd);
  const double u1 = std::min(std::max({px[0], px[1], px[2]}), cu + rd);
  const double v0 = std::max(std::min({py[0], py[1], py[2]}), cv - rd);
  const double v1 = std::min(std::max({py[0], py[1], py[2]}), cv + rd);
  if (!(u1 > u0 && v1 > v0)) {
    EXPECT_EQ(exact, 0);
    return;
  }
  const double box = (u1 - u0) * (v1 - v0);
  const double orient = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
  Rng rng(seed, 0);
  size_t hits = 0;
  for (size_t s = 0; s < samples; ++s) {
    const double u = u0 + (u1 - u0) * uniform53(rng), w = v0 + (v1 - v0) * uniform53(rng);
    bool in = true;
    for (int i = 0; i < 3 && in; ++i) {
      const int j = (i + 1) % 3;
      const double e = (px[j] - px[i]) * (w - py[i]) - (u - px[i]) * (py[j] - py[i]);
      in = e * orient >= 0;
    }
    if (!in) continue;
    const Vec3d q = o + e1 * u + e2 * w - k.centre;
    if (length_squared(q) > k.r * k.r) continue;
    if (k.h != kInf && std::fabs(dot(k.n, q)) > k.h) continue;
    ++hits;
  }
  const double p = std::clamp(exact / box, 0.0, 1.0);
  const double sigma = box * std::sqrt(p * (1 - p) / double(samples));
  const double estimate = box * double(hits) / double(samples);
  EXPECT_NEAR(exact, estimate, 5 * sigma + box / double(samples))
      << "Monte Carlo " << estimate << " (" << hits << " of " << samples << " in a box of " << box
      << "), sigma " << sigma;
}

// --- closed forms -----------------------------------------------------------

TEST(ClippedArea, DiscInsideTheTriangleIsTheWholeDisc) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(-10, -10), b = f.at(12, -9), c = f.at(1, 14);
  expect_relative(triangle_ball_area(a, b, c, f.at(0.5, 0.25), 1.5), kPi * 2.25);
  // Off the plane by d: the plane cuts a disc of radius sqrt(r^2 - d^2).
  for (double d : {0.3, -0.9, 1.49})
    expect_relative(triangle_ball_area(a, b, c, f.at(0.5, 0.25, d), 1.5),
                    kPi * (1.5 * 1.5 - d * d));
  // Tangent to an edge from inside: the incircle of an equilateral triangle.
  const double s = 2.0, inradius = s / (2 * std::sqrt(3.0));
  const Vec3d p = f.at(0, 0), q = f.at(s, 0), t = f.at(s / 2, s * std::sqrt(3.0) / 2);
  expect_relative(triangle_ball_area(p, q, t, f.at(s / 2, inradius), inradius),
                  kPi * inradius * inradius);
}

TEST(ClippedArea, TriangleInsideTheDiscIsTheWholeTriangle) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(0, 0), b = f.at(1, 0.1), c = f.at(0.3, 0.8);
  const double area = triangle_area(a, b, c);
  expect_relative(triangle_ball_area(a, b, c, f.at(0.4, 0.3, 0.2), 2.0), area);
  expect_relative(triangle_ball_area(a, b, c, f.at(0.4, 0.3, -5), 1e3), area);  // r 1e3 x
  // Every vertex on the circle (the circumcircle of a right triangle: its
  // hypotenuse is a diameter): still the whole triangle.
  const Vec3d p = f.at(0, 0), q = f.at(3, 0), t = f.at(0, 4);
  expect_relative(triangle_ball_area(p, q, t, f.at(1.5, 2), 2.5), 6);
}

TEST(ClippedArea, DiscCentredOnALongEdgeIsAHalfDisc) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(-1e3, 0), b = f.at(1e3, 0), c = f.at(0, 1e3);
  for (double x : {0.0, 0.37, -250.0}) {
    expect_relative(triangle_ball_area(a, b, c, f.at(x, 0), 1), kPi / 2);
    expect_relative(triangle_ball_area(a, b, c, f.at(x, 0, 0.6), 1), kPi * 0.64 / 2);
  }
}

TEST(ClippedArea, DiscCentredOnAVertexIsTheWedgeOfItsAngle) {
  const Frame f = tilted_frame();
  for (double theta : {1e-3, 0.1, 1.0, kPi / 2, 2.5, 3.1}) {
    const Vec3d a = f.at(0, 0), b = f.at(1e3, 0),
                c = f.at(1e3 * std::cos(theta), 1e3 * std::sin(theta));
    expect_relative(triangle_ball_area(a, b, c, a, 2), theta * 4 / 2);
    expect_relative(triangle_ball_area(b, c, a, a, 2), theta * 4 / 2);
  }
}

TEST(ClippedArea, ChordAtDistanceDCutsACircularSegment) {
  const Frame f = tilted_frame();
  const double r = 1.5;
  // A triangle 20 r wide: at 1e3 r the rounding of the tilted vertices
  // alone moves a thin segment's area by ~1e-9 of itself.
  for (double d : {0.0, 0.2, 0.75, 1.2, 1.49, 1.4999, 1.499999}) {
    // The triangle beyond the chord y = d: the segment; the one on the
    // centre's side of it: the rest of the disc.
    const Vec3d a = f.at(-30, d), b = f.at(30, d);
    const double beyond = triangle_ball_area(a, b, f.at(0, 30), f.at(0, 0), r);
    // Thinner than 1e-6 r, the segment's area nears the sum's rounding (ulps
    // of r^2, the sectors' size): its error is checked against that instead.
    if (d < 1.49999)
      expect_relative(beyond, segment_area(r, d));
    else
      EXPECT_NEAR(beyond, segment_area(r, d), 1e-15 * r * r) << d;
    expect_relative(triangle_ball_area(a, b, f.at(0, -30), f.at(0, 0), r),
                    kPi * r * r - segment_area(r, d));
  }
}

TEST(ClippedArea, SlabAcrossTheTriangleCutsTheDiscToAStrip) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(-1e3, -1e3), b = f.at(1e3, -1e3), c = f.at(0, 1e3);
  const double r = 2;
  // n in the triangle's plane: the strip |v - 0.25| <= h of the disc.
  for (double h : {0.1, 1.0, 1.7, 1.99}) {
    const Vec3d centre = f.at(0.5, 0.25);
    expect_relative(triangle_ball_slab_area(a, b, c, centre, r, f.e2, h),
                    disc_strip_area(r, -h, h));
    expect_relative(triangle_ball_slab_area(a, b, c, centre, r, -f.e2, h),
                    disc_strip_area(r, -h, h));
  }
  // h >= r: the whole disc, in one clip or none.
  expect_relative(triangle_ball_slab_area(a, b, c, f.at(0, 0), r, f.e1, 2.5), kPi * r * r);
  // A tilted normal and the centre off the plane by w: n . (y - centre) =
  // sin(phi) v - cos(phi) w, a strip of the disc of radius sqrt(r^2 - w^2).
  for (double phi : {0.3, 1.0, 1.4}) {
    for (double w : {0.0, 0.5, -1.2}) {
      const Vec3d n = f.e2 * std::sin(phi) + f.e3 * std::cos(phi);
      const double h = 0.4, rd = std::sqrt(r * r - w * w);
      const double y1 = (std::cos(phi) * w - h) / std::sin(phi);
      const double y2 = (std::cos(phi) * w + h) / std::sin(phi);
      expect_relative_or_tiny(triangle_ball_slab_area(a, b, c, f.at(0, 0, w), r, n, h),
                              disc_strip_area(rd, y1, y2), r);
    }
  }
}

TEST(ClippedArea, SlabParallelToTheTriangleKeepsAllOrNothing) {
  // Axis-aligned so that the boundary case h = |d| is exact.
  const Vec3d a{-3, -3, 0}, b{5, -3, 0}, c{0, 6, 0}, n{0, 0, 1};
  const Vec3d centre{0.25, 0.5, 0.25};
  const double whole = triangle_ball_area(a, b, c, centre, 1);
  expect_relative(whole, kPi * (1 - 0.0625));
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 1, n, 0.25), whole);
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 1, -n, 0.3), whole);
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 1, n, 0.2499), 0);
  // Tilted frame: parallel up to rounding, well inside or well outside.
  const Frame f = tilted_frame();
  const Vec3d p = f.at(-3, -3), q = f.at(5, -3), t = f.at(0, 6);
  const double tilted = triangle_ball_area(p, q, t, f.at(0.25, 0.5, 0.25), 1);
  EXPECT_EQ(triangle_ball_slab_area(p, q, t, f.at(0.25, 0.5, 0.25), 1, f.e3, 0.26), tilted);
  EXPECT_EQ(triangle_ball_slab_area(p, q, t, f.at(0.25, 0.5, 0.25), 1, f.e3, 0.24), 0);
}

TEST(ClippedArea, InfiniteSlabIsTheBall) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(0, 0), b = f.at(1, 0.2), c = f.at(0.4, 0.9), centre = f.at(0.5, 0.5, 0.1);
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 0.4, f.e1, kInf),
            triangle_ball_area(a, b, c, centre, 0.4));
  // A slab wider than the ball, though it clips nothing, gives the same.
  EXPECT_NEAR(triangle_ball_slab_area(a, b, c, centre, 0.4, normalize(Vec3d(1, 2, 3)), 0.41),
              triangle_ball_area(a, b, c, centre, 0.4), 1e-15);
  // h = 0 across the triangle: a strip of width 0.
  EXPECT_NEAR(triangle_ball_slab_area(a, b, c, centre, 0.4, f.e1, 0), 0, 1e-15);
}

TEST(ClippedArea, ConvexPolygonInEitherWindingAndWithRepeatedVertices) {
  // The unit square about the origin and a disc of radius 0.6: four segments
  // of chord distance 0.5 cut off.
  const double x[] = {-0.5, 0.5, 0.5, -0.5}, y[] = {-0.5, -0.5, 0.5, 0.5};
  const double want = kPi * 0.36 - 4 * segment_area(0.6, 0.5);
  expect_relative(convex_polygon_disc_area(x, y, 4, 0, 0, 0.6), want);
  const double xr[] = {-0.5, -0.5, 0.5, 0.5}, yr[] = {-0.5, 0.5, 0.5, -0.5};
  expect_relative(convex_polygon_disc_area(xr, yr, 4, 0, 0, 0.6), want);
  const double xd[] = {-0.5, 0.5, 0.5, 0.5, -0.5, -0.5}, yd[] = {-0.5, -0.5, -0.5, 0.5, 0.5, 0.5};
  expect_relative(convex_polygon_disc_area(xd, yd, 6, 0, 0, 0.6), want);
  // Moved with the disc, far from the origin.
  double xm[4], ym[4];
  for (int i = 0; i < 4; ++i) xm[i] = x[i] + 1e3, ym[i] = y[i] - 2e3;
  expect_relative(convex_polygon_disc_area(xm, ym, 4, 1e3, -2e3, 0.6), want);
  // A disc beside the square touching a side from outside, and one far away.
  EXPECT_NEAR(convex_polygon_disc_area(x, y, 4, 1.1, 0, 0.6), 0, 1e-15);
  EXPECT_EQ(convex_polygon_disc_area(x, y, 4, 10, 10, 0.6), 0);
}

// --- Monte Carlo --------------------------------------------------------------

TEST(ClippedArea, MonteCarloTangentEdges) {
  const Frame f = tilted_frame();
  const double s = 2.0, inradius = s / (2 * std::sqrt(3.0));
  const Vec3d a = f.at(0, 0), b = f.at(s, 0), c = f.at(s / 2, s * std::sqrt(3.0) / 2);
  const Vec3d incentre = f.at(s / 2, inradius);
  expect_monte_carlo({a, b, c, incentre, inradius}, 1000000, 1);  // touching from inside
  expect_monte_carlo({a, b, c, incentre, inradius * (1 + 1e-6)}, 1000000, 2);  // just crossing
  expect_monte_carlo({a, b, c, incentre, inradius * 1.01}, 1000000, 3);
  // Touching edge ab from outside (area 0), and just crossing it.
  EXPECT_NEAR(triangle_ball_area(a, b, c, f.at(0.7, -0.3), 0.3), 0, 1e-15);
  expect_monte_carlo({a, b, c, f.at(0.7, -0.3), 0.3 * (1 + 1e-3)}, 1000000, 4);
  expect_relative(triangle_ball_area(a, b, c, f.at(0.7, -0.3), 0.3 * (1 + 1e-3)),
                  segment_area(0.3 * (1 + 1e-3), 0.3), 1e-6);
}

TEST(ClippedArea, MonteCarloVertexOnTheCircle) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(0, 0), b = f.at(1, 0.1), c = f.at(0.3, 0.9);
  for (const Vec3d& centre : {f.at(0.45, 0.3), f.at(-0.2, 0.4), f.at(0.5, -0.4, 0.2)}) {
    const double r = length(a - centre);
    expect_monte_carlo({a, b, c, centre, r}, 1000000, 10);
    expect_monte_carlo({b, c, a, centre, r}, 200000, 11);
  }
}

TEST(ClippedArea, MonteCarloSlivers) {
  const Frame f = tilted_frame();
  const double angle = 1e-6;
  const Vec3d a = f.at(0, 0), b = f.at(1, 0), c = f.at(std::cos(angle), std::sin(angle));
  expect_monte_carlo({a, b, c, f.at(0.5, 0), 0.2}, 1000000, 20);
  expect_monte_carlo({a, b, c, f.at(0.95, 0.1, 0.05), 0.15}, 1000000, 21);
  expect_monte_carlo({b, c, a, f.at(0.1, -0.05), 0.12}, 1000000, 22);
  expect_monte_carlo({a, b, c, f.at(0.6, 0, 0.1), 0.3, normalize(f.e1 + f.e3), 0.05}, 1000000, 23);
}

TEST(ClippedArea, MonteCarloBallFarLargerAndFarSmaller) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(0, 0), b = f.at(1, 0.1), c = f.at(0.3, 0.9);
  // r 1e3 times the triangle, its sphere crossing the triangle.
  expect_monte_carlo({a, b, c, f.at(0.4, 1e3 + 0.4), 1e3}, 1000000, 30);
  expect_monte_carlo({a, b, c, f.at(0.4, 0.3, 999.9), 1e3}, 1000000, 31);
  // r 1e-3 times the triangle, about a vertex.
  expect_monte_carlo({a, b, c, f.at(0.4e-3, 0.3e-3), 1e-3}, 1000000, 32);
  expect_monte_carlo({a, b, c, f.at(-0.5e-3, 0.2e-3), 1e-3}, 1000000, 33);
  expect_monte_carlo({a, b, c, c + f.e2 * 0.5e-3 + f.e3 * 0.5e-3, 1e-3}, 1000000, 34);
}

TEST(ClippedArea, MonteCarloObliqueAndNearlyParallelSlabs) {
  const Frame f = tilted_frame();
  const Vec3d a = f.at(0, 0), b = f.at(1, 0.1), c = f.at(0.3, 0.9), centre = f.at(0.4, 0.3, 0.3);
  const double whole = triangle_ball_area(a, b, c, centre, 1);
  uint64_t seed = 40;
  // n tilted from the triangle's normal by `tilt`: on the triangle,
  // s = n . (y - centre) = -0.3 cos(tilt) + sin(tilt) (v - 0.3), and h = |s(v0)|
  // puts one of the slab's planes across the triangle along v = v0, for a
  // tilt of 1e-6 as well (s then varies by 1e-6 over the triangle).
  for (double tilt : {1.2, 0.3, 1e-3, 1e-6}) {
    const Vec3d n = f.e3 * std::cos(tilt) + f.e2 * std::sin(tilt);
    for (double v0 : {0.2, 0.45, 0.8}) {
      const double h = std::fabs(-0.3 * std::cos(tilt) + std::sin(tilt) * (v0 - 0.3));
      SCOPED_TRACE(testing::Message() << "tilt " << tilt << ", v0 " << v0);
      const double area = triangle_ball_slab_area(a, b, c, centre, 1, n, h);
      EXPECT_GT(area, 0);
      EXPECT_LT(area, whole);
      expect_monte_carlo({a, b, c, centre, 1, n, h}, 500000, seed++);
    }
  }
}

TEST(ClippedArea, MonteCarloRandomTrianglesBallsAndSlabs) {
  Rng rng(5, 0);
  const auto point = [&](double s) {
    return Vec3d(s * (2 * uniform53(rng) - 1), s * (2 * uniform53(rng) - 1),
                 s * (2 * uniform53(rng) - 1));
  };
  for (int i = 0; i < 24; ++i) {
    Case k{point(1), point(1), point(1), point(0.8), 0.2 + 0.8 * uniform53(rng)};
    if (i % 2 == 1) {  // arbitrary slab normals
      k.n = normalize(point(1));
      k.h = k.r * uniform53(rng);
    }
    expect_monte_carlo(k, 200000, 100 + uint64_t(i));
  }
}

// --- invariance ---------------------------------------------------------------

TEST(ClippedArea, SameUnderVertexOrderWindingTranslationAndScale) {
  Rng rng(7, 0);
  const auto point = [&](double s) {
    return Vec3d(s * (2 * uniform53(rng) - 1), s * (2 * uniform53(rng) - 1),
                 s * (2 * uniform53(rng) - 1));
  };
  const Vec3d shift{1e3, -1e3, 1e3};
  for (int i = 0; i < 200; ++i) {
    Case k{point(1), point(1), point(1), point(0.8), 0.2 + 0.8 * uniform53(rng)};
    if (i % 2 == 1) {
      k.n = normalize(point(1));
      k.h = k.r * uniform53(rng);
    }
    const double area = area_of(k);
    // Errors are a few ulps of the largest terms: relative to the largest
    // area the pair could have.
    const double bound = std::min(triangle_area(k.a, k.b, k.c), kPi * k.r * k.r);
    const std::array<Vec3d, 3> v = {k.a, k.b, k.c};
    const int order[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    for (const auto& o : order) {
      Case p = k;
      p.a = v[o[0]], p.b = v[o[1]], p.c = v[o[2]];
      EXPECT_NEAR(area_of(p), area, 1e-12 * bound) << "case " << i;
    }
    Case t = k;
    t.a += shift, t.b += shift, t.c += shift, t.centre += shift;
    EXPECT_NEAR(area_of(t), area, 1e-9 * bound) << "case " << i;
    for (double s : {1e-3, 1e3}) {
      Case z = k;
      z.a *= s, z.b *= s, z.c *= s, z.centre *= s, z.r *= s, z.h *= s;
      EXPECT_NEAR(area_of(z) / (s * s), area, 1e-12 * bound) << "case " << i;
    }
  }
}

// --- degenerate and non-finite input ----------------------------------------

TEST(ClippedArea, DegenerateInputGivesZero) {
  const Vec3d a{0, 0, 0}, b{1, 0, 0}, c{0.5, 1, 0}, centre{0.4, 0.3, 0};
  EXPECT_EQ(triangle_ball_area(a, b, Vec3d(2, 0, 0), centre, 1), 0);  // collinear
  EXPECT_EQ(triangle_ball_area(a, a, c, centre, 1), 0);               // a repeated vertex
  EXPECT_EQ(triangle_ball_area(a, a, a, a, 1), 0);                    // a point
  EXPECT_EQ(triangle_ball_area(a, b, c, centre, 0), 0);
  EXPECT_EQ(triangle_ball_area(a, b, c, centre, -1), 0);
  EXPECT_EQ(triangle_ball_area(a, b, c, Vec3d(0.4, 0.3, 1), 1), 0);  // plane only touches
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 1, Vec3d(1, 0, 0), -0.1), 0);
  const double x[] = {0, 1, 2}, y[] = {0, 1, 2};
  EXPECT_EQ(convex_polygon_disc_area(x, y, 3, 1, 1, 1), 0);  // collinear polygon
  EXPECT_EQ(convex_polygon_disc_area(x, y, 2, 1, 1, 1), 0);
  EXPECT_EQ(convex_polygon_disc_area(x, y, 0, 1, 1, 1), 0);
}

TEST(ClippedArea, NonFiniteInputGivesZero) {
  const Vec3d a{0, 0, 0}, b{1, 0, 0}, c{0.5, 1, 0}, centre{0.4, 0.3, 0}, n{0, 1, 0};
  ASSERT_GT(triangle_ball_slab_area(a, b, c, centre, 0.5, n, 0.1), 0);
  for (double bad : {kNaN, kInf, -kInf}) {
    const Vec3d v{bad, 0, 0};
    EXPECT_EQ(triangle_ball_area(v, b, c, centre, 0.5), 0);
    EXPECT_EQ(triangle_ball_area(a, v, c, centre, 0.5), 0);
    EXPECT_EQ(triangle_ball_area(a, b, v, centre, 0.5), 0);
    EXPECT_EQ(triangle_ball_area(a, b, c, v, 0.5), 0);
    EXPECT_EQ(triangle_ball_area(a, b, c, centre, bad), 0);
    EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 0.5, v, 0.1), 0);
    EXPECT_EQ(triangle_ball_slab_area(v, b, c, centre, 0.5, n, 0.1), 0);
    const double x[] = {0, 1, bad}, y[] = {0, 0, 1};
    EXPECT_EQ(convex_polygon_disc_area(x, y, 3, 0.2, 0.2, 1), 0);
    const double xs[] = {0, 1, 0}, ys[] = {0, 0, 1};
    EXPECT_EQ(convex_polygon_disc_area(xs, ys, 3, bad, 0.2, 1), 0);
    EXPECT_EQ(convex_polygon_disc_area(xs, ys, 3, 0.2, 0.2, bad), 0);
  }
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 0.5, n, kNaN), 0);
  EXPECT_EQ(triangle_ball_slab_area(a, b, c, centre, 0.5, n, -kInf), 0);
}

TEST(ClippedArea, NeverNegativeNorNaNNorAboveItsBounds) {
  // Nasty but finite: vertices on the circle, centres on edges and vertices,
  // tiny and huge radii, repeated and nearly collinear vertices.
  Rng rng(9, 0);
  const auto pick = [&](int n) { return int(rng.next_u32() % uint32_t(n)); };
  const double radii[] = {1e-300, 1e-12, 1e-3, 0.5, 1, 1e3, 1e12};
  for (int i = 0; i < 20000; ++i) {
    Vec3d v[3];
    for (auto& p : v) p = Vec3d(pick(3) - 1.0, pick(3) - 1.0, pick(2) * 1e-9);
    if (pick(4) == 0) v[2] = v[0] + (v[1] - v[0]) * 0.5 + Vec3d(0, 0, 1e-15);
    Vec3d centre = pick(2) ? v[pick(3)] : (v[pick(3)] + v[pick(3)]) * 0.5;
    centre += Vec3d(0, 0, pick(3) * 0.5);
    double r = pick(3) ? radii[pick(7)] : length(v[pick(3)] - centre);
    const Vec3d n = normalize(Vec3d(pick(3) - 1.0, pick(3) - 1.0, pick(3) - 1.0 + 1e-3));
    const double h = pick(2) ? 0.0 : r * uniform53(rng);
    for (double area : {triangle_ball_area(v[0], v[1], v[2], centre, r),
                        triangle_ball_slab_area(v[0], v[1], v[2], centre, r, n, h)}) {
      ASSERT_TRUE(area >= 0) << "case " << i << ": " << area;
      // The 3D area here and the 2D one inside differ in rounding: a few
      // ulps of the squared edges (the slivers' areas are that small).
      ASSERT_LE(area, std::min(triangle_area(v[0], v[1], v[2]), kPi * r * r) * (1 + 1e-12) + 1e-14)
          << "case " << i;
    }
  }
  // Near the ends of the double range: never NaN nor negative; finite
  // whenever the area itself is (the work is in units of r: only the sizes
  // relative to r must stay within ~1e75), infinite when it overflows.
  const double big = 1e300, tiny = 1e-300;
  for (double s : {big, 1e200, 1e150, 1.0, 1e-150, tiny}) {
    for (double r : {big, 1e150, 1.0, 1e-150, tiny}) {
      const Vec3d a{-s, -s, 0}, b{s, -s, 0}, c{0, s, s}, centre{0, 0, 0};
      for (double area : {triangle_ball_area(a, b, c, centre, r),
                          triangle_ball_slab_area(a, b, c, centre, r, Vec3d(0, 1, 0), r / 2),
                          triangle_ball_slab_area(a, b, c, centre, r, Vec3d(0, 0, 1), big)}) {
        EXPECT_TRUE(area >= 0) << s << " " << r << ": " << area;
        if (s <= 1e150 && r <= 1e150) {
          EXPECT_TRUE(std::isfinite(area)) << s << " " << r;
        }
      }
    }
    // The same triangle and ball at any magnitude: the same area relative to r^2.
    if (s >= 1e-150 && s <= 1e150) {
      const Vec3d a{-s, -s, 0}, b{s, -s, 0}, c{0, s, s};
      EXPECT_NEAR(triangle_ball_area(a, b, c, {0, 0, 0}, s / 2) / (s * s),
                  triangle_ball_area({-1, -1, 0}, {1, -1, 0}, {0, 1, 1}, {0, 0, 0}, 0.5), 1e-15)
          << s;
    }
  }
}

}  // namespace
}  // namespace pmlab
