// The exact area of a triangle inside a ball (and a slab): what `--area
// surface` divides the photons' power by, so that the area and the photons
// describe the same region. Closed forms in double, no allocation.
//
// Non-finite input (NaN or infinity anywhere, except h = +infinity, which
// means no slab) gives 0, as do r <= 0 and degenerate triangles or polygons.
// The result is never NaN or negative for finite input. The triangle
// functions work in units of r, so any magnitude is fine as long as the
// triangle's size and distance stay within ~1e75 r (an area beyond double's
// range is +infinity); the polygon function takes coordinates as they are
// (keep |x - cx|, |y - cy| and r within ~1e75 of 1, as scene units are).
// Accuracy: beyond what the inputs' own rounding implies, an absolute error
// of a few ulps of r^2 (the sectors' size; measured ~1e-16 r^2), so ~1e-15
// relative unless the area is a thin sliver of the disc.
#pragma once

#include <cstddef>

#include "base/vec3.h"

namespace pmlab {

// Area of the convex polygon p[0..count) (counter-clockwise or clockwise,
// count >= 3; fewer, or a degenerate polygon, gives 0) intersected with the
// disc of radius r about (cx, cy). Closed form: the sum over edges of the
// signed area of (centre, edge) ∩ disc, each a triangle part plus
// circular-sector parts.
double convex_polygon_disc_area(const double* x, const double* y, size_t count, double cx,
                                double cy, double r);

// Area of triangle (a, b, c) ∩ ball(centre, r): the triangle's plane cuts the
// ball in a disc about the centre's projection, of radius sqrt(r^2 - d^2)
// (0 when |d| >= r, d the centre's distance to the plane).
double triangle_ball_area(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& centre,
                          double r);

// The same, also clipped to the slab |n . (y - centre)| <= h (n unit, h >= 0;
// h < 0 gives 0): the triangle is first cut by the slab's two planes (a convex
// polygon of up to 5 vertices), then intersected with the disc. A triangle
// parallel to the slab (its distance along n constant to within rounding) is
// kept whole or dropped whole; h = +infinity is triangle_ball_area.
double triangle_ball_slab_area(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& centre,
                               double r, const Vec3d& n, double h);

}  // namespace pmlab
