#include "scene/triangulate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace pmlab {
namespace {

using Tri = std::array<uint32_t, 3>;
using Ring = std::vector<Vec3d>;
constexpr double kPi = 3.14159265358979323846;

Vec3d Newell(const Ring& ring) {
  Vec3d n;
  for (size_t i = 0; i < ring.size(); ++i) n += cross(ring[i], ring[(i + 1) % ring.size()]);
  return n;
}

double NewellArea(const Ring& ring) {
  return length(Newell(ring)) / 2;
}

// Area of the triangle, negative when it faces away from `normal`.
double SignedArea(const Ring& ring, const Tri& t, const Vec3d& normal) {
  const Vec3d c = cross(ring[t[1]] - ring[t[0]], ring[t[2]] - ring[t[0]]);
  return dot(c, normalize(normal)) / 2;
}

Ring Planar(const std::vector<std::array<double, 2>>& xy, double z = 0) {
  Ring ring;
  for (const auto& p : xy) ring.push_back({p[0], p[1], z});
  return ring;
}

Ring Reversed(Ring ring) {
  std::reverse(ring.begin(), ring.end());
  return ring;
}

Ring Rotated(Ring ring, size_t k) {
  std::rotate(ring.begin(), ring.begin() + k % ring.size(), ring.end());
  return ring;
}

std::vector<Tri> Triangulate(const Ring& ring, const Vec3d& normal) {
  std::vector<Tri> tris;
  const int count = triangulate(ring, normal, tris);
  EXPECT_EQ(count, static_cast<int>(tris.size()));
  return tris;
}

// n - 2 triangles of distinct, in-range indices.
void ExpectWellFormed(const Ring& ring, const std::vector<Tri>& tris) {
  ASSERT_EQ(tris.size(), ring.size() - 2);
  for (const Tri& t : tris) {
    for (uint32_t i : t) ASSERT_LT(i, ring.size());
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
  }
}

// The areas sum to the Newell area and no triangle faces backwards (zero-area
// ones, from collinear or repeated vertices, are fine).
void ExpectExactArea(const Ring& ring, const std::vector<Tri>& tris, double rel = 1e-9) {
  const Vec3d normal = Newell(ring);
  const double area = NewellArea(ring);
  double sum = 0;
  for (const Tri& t : tris) {
    const double a = SignedArea(ring, t, normal);
    EXPECT_GE(a, -1e-12 * area) << "backward triangle " << t[0] << " " << t[1] << " " << t[2];
    sum += a;
  }
  EXPECT_NEAR(sum, area, rel * area);
}

struct P2 {
  double x, y;
};

double Orient(const P2& a, const P2& b, const P2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Checks at random points that the triangles cover the polygon exactly once
// and nothing outside it: the number of triangles containing a point equals
// the ring's winding number there (1 inside, 0 outside, holes included).
void ExpectExactCover(const Ring& ring, const std::vector<Tri>& tris, int samples = 4000) {
  const Vec3d n = Newell(ring);
  int k = 2;
  if (std::fabs(n.x) >= std::fabs(n.y) && std::fabs(n.x) >= std::fabs(n.z)) {
    k = 0;
  } else if (std::fabs(n.y) >= std::fabs(n.z)) {
    k = 1;
  }
  int i = (k + 1) % 3, j = (k + 2) % 3;
  if (n[k] < 0) std::swap(i, j);
  std::vector<P2> p;
  for (const Vec3d& v : ring) p.push_back({v[i] - ring[0][i], v[j] - ring[0][j]});
  P2 lo = p[0], hi = p[0];
  for (const P2& q : p) {
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
  }
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y);
  int failures = 0;
  for (int s = 0; s < samples && failures < 5; ++s) {
    const P2 q{ux(rng), uy(rng)};
    int winding = 0;
    for (size_t e = 0; e < p.size(); ++e) {
      const P2& a = p[e];
      const P2& b = p[(e + 1) % p.size()];
      if (a.y <= q.y) {
        if (b.y > q.y && Orient(a, b, q) > 0) ++winding;
      } else if (b.y <= q.y && Orient(a, b, q) < 0) {
        --winding;
      }
    }
    int covered = 0;
    for (const Tri& t : tris) {
      const double o0 = Orient(p[t[0]], p[t[1]], q);
      const double o1 = Orient(p[t[1]], p[t[2]], q);
      const double o2 = Orient(p[t[2]], p[t[0]], q);
      covered += (o0 > 0 && o1 > 0 && o2 > 0) || (o0 < 0 && o1 < 0 && o2 < 0);
    }
    if (covered != winding) {
      ++failures;
      ADD_FAILURE() << "point (" << q.x << ", " << q.y << "): winding " << winding << ", covered "
                    << covered << " times";
    }
  }
}

// All of the above for a simple or weakly simple planar ring.
void ExpectCorrect(const Ring& ring, int samples = 4000) {
  SCOPED_TRACE(::testing::Message() << "ring of " << ring.size());
  const std::vector<Tri> tris = Triangulate(ring, Newell(ring));
  ExpectWellFormed(ring, tris);
  if (::testing::Test::HasFatalFailure()) return;
  ExpectExactArea(ring, tris);
  ExpectExactCover(ring, tris, samples);
}

// Every rotation of the ring, so that each vertex gets to be first (which
// matters for the quad split and for where a bridge sits in the ring).
void ExpectCorrectAllRotations(const Ring& ring) {
  for (size_t k = 0; k < ring.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "rotated by " << k);
    ExpectCorrect(Rotated(ring, k));
  }
}

Ring LShape(double z = 0) {
  return Planar({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, z);
}

Ring SquareWithBridgedHole() {
  // Outer square CCW from (0,0), back to (0,0), bridge to the hole, hole
  // clockwise, back over the bridge.
  return Planar({{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 0}, {1, 1}, {1, 3}, {3, 3}, {3, 1}, {1, 1}});
}

TEST(Triangulate, FewerThanThreeVerticesGiveNothing) {
  std::vector<Tri> tris;
  EXPECT_EQ(triangulate({}, {0, 0, 1}, tris), 0);
  EXPECT_EQ(triangulate({{0, 0, 0}, {1, 0, 0}}, {0, 0, 1}, tris), 0);
  EXPECT_TRUE(tris.empty());
}

TEST(Triangulate, TriangleIsItself) {
  std::vector<Tri> tris{{7, 7, 7}};
  EXPECT_EQ(triangulate({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 0, 1}, tris), 1);
  ASSERT_EQ(tris.size(), 2u);  // appends
  EXPECT_EQ(tris[1], (Tri{0, 1, 2}));
}

TEST(Triangulate, Square) {
  const Ring square = Planar({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  ExpectCorrectAllRotations(square);
  const std::vector<Tri> tris = Triangulate(square, Newell(square));
  ASSERT_EQ(tris.size(), 2u);
  for (const Tri& t : tris) EXPECT_DOUBLE_EQ(SignedArea(square, t, {0, 0, 1}), 0.5);
}

TEST(Triangulate, RegularHexagon) {
  Ring hex;
  for (int i = 0; i < 6; ++i) hex.push_back({std::cos(i * kPi / 3), std::sin(i * kPi / 3), 0});
  ExpectCorrectAllRotations(hex);
  const std::vector<Tri> tris = Triangulate(hex, Newell(hex));
  double sum = 0;
  for (const Tri& t : tris) sum += SignedArea(hex, t, {0, 0, 1});
  EXPECT_NEAR(sum, 1.5 * std::sqrt(3.0), 1e-12);
}

TEST(Triangulate, LShape) {
  ExpectCorrectAllRotations(LShape());
  EXPECT_NEAR(NewellArea(LShape()), 3.0, 1e-12);
}

TEST(Triangulate, FivePointedStar) {
  Ring star;
  for (int i = 0; i < 10; ++i) {
    const double r = i % 2 ? 0.4 : 1.0;
    star.push_back({r * std::cos(i * kPi / 5), r * std::sin(i * kPi / 5), 0});
  }
  ExpectCorrectAllRotations(star);
}

TEST(Triangulate, Arrow) {
  ExpectCorrectAllRotations(
      Planar({{0, 0.4}, {2, 0.4}, {2, 0}, {3, 0.5}, {2, 1}, {2, 0.6}, {0, 0.6}}));
}

TEST(Triangulate, ConcaveQuadDart) {
  // Reflex at (0.5, 1); each rotation puts it at a different index.
  const Ring dart = Planar({{0, 0}, {2, 1}, {0, 2}, {0.5, 1}});
  ExpectCorrectAllRotations(dart);
  ExpectCorrectAllRotations(Reversed(dart));
}

TEST(Triangulate, CombShape) {
  // Many reflex vertices, teeth whose tips line up.
  std::vector<std::array<double, 2>> xy{{0, 0}, {9, 0}};
  for (int t = 4; t >= 0; --t) {
    xy.push_back({2.0 * t + 1, 3});
    xy.push_back({2.0 * t, 3});
    if (t > 0) {
      xy.push_back({2.0 * t, 1});
      xy.push_back({2.0 * t - 1, 1});
    }
  }
  ExpectCorrectAllRotations(Planar(xy));
}

TEST(Triangulate, SquareWithHoleJoinedByBridge) {
  const Ring ring = SquareWithBridgedHole();
  EXPECT_NEAR(NewellArea(ring), 16.0 - 4.0, 1e-12);
  ExpectCorrectAllRotations(ring);
}

TEST(Triangulate, HoleBridgedFromEdgeMidpointsWithCollinearBridge) {
  // The bridge runs from a vertex in the middle of the outer bottom edge
  // straight up to one in the middle of the hole's bottom edge, meeting both
  // at right angles.
  const Ring ring = Planar({{2, 0},
                            {4, 0},
                            {4, 4},
                            {0, 4},
                            {0, 0},
                            {2, 0},
                            {2, 1},
                            {1, 1},
                            {1, 3},
                            {3, 3},
                            {3, 1},
                            {2, 1}});
  EXPECT_NEAR(NewellArea(ring), 12.0, 1e-12);
  ExpectCorrectAllRotations(ring);
}

TEST(Triangulate, TwoHolesJoinedByBridges) {
  // Outer 0..6 x 0..3, holes [1,2]x[1,2] and [4,5]x[1,2], each bridged to the
  // outer bottom-left / bottom-right corners.
  const Ring ring = Planar({{0, 0},
                            {1, 1},
                            {1, 2},
                            {2, 2},
                            {2, 1},
                            {1, 1},
                            {0, 0},
                            {6, 0},
                            {5, 1},
                            {4, 1},
                            {4, 2},
                            {5, 2},
                            {5, 1},
                            {6, 0},
                            {6, 3},
                            {0, 3}});
  EXPECT_NEAR(NewellArea(ring), 18.0 - 2.0, 1e-12);
  ExpectCorrectAllRotations(ring);
}

TEST(Triangulate, CollinearVerticesOnAnEdge) {
  const Ring ring = Planar({{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 3}, {1.5, 3}, {0, 3}});
  ExpectCorrectAllRotations(ring);
}

TEST(Triangulate, RepeatedConsecutiveVertex) {
  ExpectCorrectAllRotations(Planar({{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}}));
  ExpectCorrectAllRotations(Planar({{0, 0}, {1, 0}, {1, 0}, {1, 0}, {2, 1}, {0, 1}}));
}

TEST(Triangulate, ClockwiseRingWithItsOwnNormal) {
  // Clockwise seen from +z, so the Newell normal points to -z: the triangles
  // must face -z too.
  const Ring ring = Reversed(LShape());
  const Vec3d normal = Newell(ring);
  EXPECT_LT(normal.z, 0);
  ExpectCorrectAllRotations(ring);
  const std::vector<Tri> tris = Triangulate(ring, {0, 0, -1});
  double sum = 0;
  for (const Tri& t : tris) {
    EXPECT_GT(SignedArea(ring, t, {0, 0, -1}), 0);
    sum += SignedArea(ring, t, {0, 0, -1});
  }
  EXPECT_NEAR(sum, 3.0, 1e-12);
}

TEST(Triangulate, NormalOppositeToTheRingStillFollowsTheRing) {
  // Not the documented use, but it must not fall apart: triangles still wind
  // like the ring.
  const Ring ring = LShape();
  const std::vector<Tri> tris = Triangulate(ring, {0, 0, -1});
  ExpectWellFormed(ring, tris);
  ExpectExactArea(ring, tris);
}

TEST(Triangulate, NonPlanarQuad) {
  const Ring quad{{0, 0, 0}, {1, 0, 0}, {1, 1, 0.3}, {0, 1, -0.2}};
  const Vec3d normal = Newell(quad);
  for (size_t k = 0; k < 4; ++k) {
    const Ring r = Rotated(quad, k);
    const std::vector<Tri> tris = Triangulate(r, normal);
    ASSERT_EQ(tris.size(), 2u);
    for (const Tri& t : tris) EXPECT_GT(SignedArea(r, t, normal), 0.1);
  }
}

TEST(Triangulate, PlaneOfConstantX) {
  // Dominant axis x, both facings.
  Ring ring;
  for (const Vec3d& p : LShape()) ring.push_back({3.5, p.x, p.y});
  ExpectCorrectAllRotations(ring);
  ExpectCorrectAllRotations(Reversed(ring));
  EXPECT_NEAR(NewellArea(ring), 3.0, 1e-12);
}

TEST(Triangulate, PlaneOfConstantY) {
  Ring ring;
  for (const Vec3d& p : SquareWithBridgedHole()) ring.push_back({p.x, -2.0, p.y});
  ExpectCorrectAllRotations(ring);
  ExpectCorrectAllRotations(Reversed(ring));
}

TEST(Triangulate, TiltedPlane) {
  // The L-shape on the plane through the origin spanned by u and v.
  const Vec3d u = normalize(Vec3d{1, 2, 0.5});
  const Vec3d v = normalize(cross(Vec3d{0.3, -0.2, 1}, u));
  Ring ring;
  for (const Vec3d& p : LShape()) ring.push_back(u * p.x + v * p.y);
  ExpectCorrectAllRotations(ring);
  EXPECT_NEAR(NewellArea(ring), 3.0, 1e-12);
}

TEST(Triangulate, FarFromTheOrigin) {
  // Float-rounded coordinates around (14678, 9605), as stored geometry would
  // be: the concave shape must survive.
  auto far = [](const Ring& local) {
    Ring ring;
    for (const Vec3d& p : local) {
      ring.push_back({static_cast<float>(14678.37 + p.x), 2.5f, static_cast<float>(9605.81 + p.y)});
    }
    return ring;
  };
  ExpectCorrectAllRotations(far(LShape()));
  ExpectCorrectAllRotations(Reversed(far(LShape())));
  Ring hole = far(SquareWithBridgedHole());
  for (Vec3d& p : hole) p = {p.x, p.z, p.y};  // also as a z-facing plane
  ExpectCorrectAllRotations(hole);
}

TEST(Triangulate, RandomStarShapedPolygons) {
  std::mt19937 rng(7);
  for (int round = 0; round < 200; ++round) {
    const int n = 5 + static_cast<int>(rng() % 120);
    // One vertex per angular sector keeps every angular gap below pi, so the
    // ring is simple and star-shaped around the origin.
    std::uniform_real_distribution<double> radius(0.1, 1.0), unit(0.0, 1.0);
    Ring ring;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * (i + unit(rng)) / n, r = radius(rng);
      ring.push_back({r * std::cos(a), r * std::sin(a), 0});
    }
    SCOPED_TRACE(::testing::Message() << "round " << round);
    ExpectCorrect(ring, 1000);
    if (HasFailure()) break;
  }
}

TEST(Triangulate, RandomAnnuliJoinedByBridges) {
  // Like concave_polygon.obj: a wobbly outer ring and a wobbly hole walked the
  // other way, joined by a bridge at angle 0 and started at a random vertex.
  std::mt19937 rng(11);
  for (int round = 0; round < 100; ++round) {
    // At least 8 outer vertices keep the outer edges clear of the hole.
    const int n_out = 8 + static_cast<int>(rng() % 60);
    const int n_in = 3 + static_cast<int>(rng() % 60);
    std::uniform_real_distribution<double> wobble(-0.1, 0.1);
    Ring outer, inner;
    for (int i = 0; i < n_out; ++i) {
      const double a = 2 * kPi * i / n_out, r = 1.0 + (i ? wobble(rng) : 0);
      outer.push_back({r * std::cos(a), r * std::sin(a), 0});
    }
    for (int i = 0; i < n_in; ++i) {
      const double a = 2 * kPi * i / n_in, r = 0.6 + (i ? wobble(rng) : 0);
      inner.push_back({r * std::cos(a), r * std::sin(a), 0});
    }
    Ring ring = outer;
    ring.push_back(outer[0]);
    ring.push_back(inner[0]);
    for (int i = n_in - 1; i >= 1; --i) ring.push_back(inner[i]);
    ring.push_back(inner[0]);
    ring = Rotated(ring, rng() % ring.size());
    SCOPED_TRACE(::testing::Message() << "round " << round);
    ExpectCorrect(ring, 1000);
    if (HasFailure()) break;
  }
}

TEST(Triangulate, BadInputStillGivesNMinus2Triangles) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Ring> rings{
      Planar({{0, 0}, {1, 1}, {1, 0}, {0, 1}}),                    // bow tie
      Planar({{0, 0}, {2, 2}, {2, 0}, {0, 2}, {-1, 1}, {-1, 0}}),  // self-crossing
      Planar({{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}}),            // all collinear
      Planar({{0, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0}}),            // one point
      Planar({{0, 0}, {1, 0}, {nan, 0}, {1, 1}, {0, 1}}),
      Planar({{0, 0}, {1, 0}, {inf, 0}, {1, 1}, {0, 1}, {-inf, 2}}),
      Planar({{0, 0}, {3, 0}, {3, 3}, {0, 3}, {1, 1}, {2, 1}, {2, 2}, {1, 2}}),  // hole, no bridge
  };
  for (const Ring& ring : rings) {
    for (const Vec3d& normal :
         {Newell(ring), Vec3d{0, 0, 1}, Vec3d{}, Vec3d{nan, 0, 0}, Vec3d{inf, 0, 1}}) {
      std::vector<Tri> tris;
      EXPECT_EQ(triangulate(ring, normal, tris), static_cast<int>(ring.size() - 2));
      ExpectWellFormed(ring, tris);
    }
  }
}

TEST(Triangulate, RandomSelfIntersectingRingsStillGiveNMinus2Triangles) {
  // Random points on a coarse grid: crossings, repeats and collinear runs
  // everywhere, so the no-ear fallbacks get exercised.
  std::mt19937 rng(3);
  for (int round = 0; round < 2000; ++round) {
    const int n = 4 + static_cast<int>(rng() % 30);
    Ring ring;
    for (int i = 0; i < n; ++i) {
      ring.push_back({static_cast<double>(rng() % 5), static_cast<double>(rng() % 5), 0.0});
    }
    std::vector<Tri> tris;
    const int count = triangulate(ring, Newell(ring), tris);
    EXPECT_EQ(count, n - 2);
    ExpectWellFormed(ring, tris);
    if (HasFailure()) break;
  }
}

TEST(Triangulate, LargeRingIsQuick) {
  // A 4000-gon saw blade with a long collinear bottom edge.
  std::vector<std::array<double, 2>> xy;
  const int teeth = 1000;
  for (int t = 0; t < teeth; ++t) {
    xy.push_back({2.0 * t, 0});
    xy.push_back({2.0 * t + 1, 0});
  }
  for (int t = teeth - 1; t >= 0; --t) {
    xy.push_back({2.0 * t + 1, 1 + 0.001 * (t % 7)});
    xy.push_back({2.0 * t + 0.5, 0.5});
  }
  const Ring ring = Planar(xy);
  const std::vector<Tri> tris = Triangulate(ring, Newell(ring));
  ExpectWellFormed(ring, tris);
  ExpectExactArea(ring, tris);
}

// The real case: tinyobjloader's own triangulation of this face gives area
// 1.82 instead of 0.2455.
TEST(Triangulate, ConcavePolygonObj) {
  PMLAB_REQUIRE_SHARED(dir);
  std::ifstream in(dir + "/scenes/polygon-edge-cases/concave_polygon.obj");
  ASSERT_TRUE(in) << "cannot open concave_polygon.obj";
  std::vector<Vec3d> positions;
  std::vector<int> face;
  int faces = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Vec3d p;
      s >> p.x >> p.y >> p.z;
      positions.push_back(p);
    } else if (tag == "f") {
      ++faces;
      for (std::string ref; s >> ref;) face.push_back(std::stoi(ref.substr(0, ref.find('/'))));
    }
  }
  ASSERT_EQ(faces, 1);
  ASSERT_EQ(face.size(), 66u);
  Ring ring;
  for (int index : face) {
    ASSERT_GE(index, 1);
    ASSERT_LE(index, static_cast<int>(positions.size()));
    // As the loader stores it: float positions.
    ring.push_back(Vec3d(Vec3f(positions[index - 1])));
  }
  const Vec3d normal = Newell(ring);
  const double area = NewellArea(ring);
  EXPECT_NEAR(area, 0.2455, 5e-4);

  const std::vector<Tri> tris = Triangulate(ring, normal);
  EXPECT_EQ(tris.size(), 64u);
  ExpectWellFormed(ring, tris);
  double sum = 0;
  for (const Tri& t : tris) {
    const double a = SignedArea(ring, t, normal);
    EXPECT_GE(a, -1e-12 * area);
    sum += a;
  }
  EXPECT_NEAR(sum, 0.2455, 5e-4);
  EXPECT_NEAR(sum, area, 1e-9 * area);
  ExpectExactCover(ring, tris, 20000);
  for (size_t k = 1; k < ring.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "rotated by " << k);
    ExpectCorrect(Rotated(ring, k));
  }
}

}  // namespace
}  // namespace pmlab
