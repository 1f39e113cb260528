// A mesh built from shapes given by their corners, for the photon tests:
// welding merges the vertices the shapes share.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "base/vec3.h"
#include "scene/mesh.h"
#include "scene/polygon_soup.h"

namespace pmlab::test {

struct Builder {
  static constexpr double kPi = 3.14159265358979323846;
  PolygonSoup soup;
  uint32_t material = soup.material_id("white");
  uint32_t group = soup.group_id("test");

  void polygon(const std::vector<Vec3d>& ring) {
    std::vector<uint32_t> ids;
    for (const Vec3d& p : ring) ids.push_back(soup.add_vertex(p));
    soup.add_polygon(ids, material, group);
  }
  // The quad c -u -v, c +u -v, c +u +v, c -u +v: it faces u x v.
  void quad(const Vec3d& c, const Vec3d& u, const Vec3d& v) {
    polygon({c - u - v, c + u - v, c + u + v, c - u + v});
  }
  // A cube of half-size h, outward normals.
  void cube(const Vec3d& c, double h) {
    const Vec3d x(h, 0, 0), y(0, h, 0), z(0, 0, h);
    quad(c + x, y, z), quad(c - x, z, y);
    quad(c + y, z, x), quad(c - y, x, z);
    quad(c + z, x, y), quad(c - z, y, x);
  }
  // A flat grid of n x n unit quads in z = 0 facing +z; the quad (fi, fj) is
  // wound the other way when fi >= 0.
  void grid(int n, int fi = -1, int fj = -1) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        std::vector<Vec3d> r = {{double(i), double(j), 0},
                                {double(i + 1), double(j), 0},
                                {double(i + 1), double(j + 1), 0},
                                {double(i), double(j + 1), 0}};
        if (i == fi && j == fj) std::reverse(r.begin(), r.end());
        polygon(r);
      }
  }
  // A UV sphere of radius 1 with `rings` bands (triangles at the poles) and
  // `segments` around, outward. Shared vertices come from one formula, so
  // they are bit-identical.
  void sphere(int rings, int segments) {
    auto at = [&](int i, int j) {
      if (i == 0) return Vec3d(0, 0, 1);
      if (i == rings) return Vec3d(0, 0, -1);
      const double t = kPi * i / rings, f = 2 * kPi * (j % segments) / segments;
      return Vec3d(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t));
    };
    for (int i = 0; i < rings; ++i)
      for (int j = 0; j < segments; ++j) {
        if (i == 0)
          polygon({at(0, 0), at(1, j), at(1, j + 1)});
        else if (i == rings - 1)
          polygon({at(i, j), at(rings, 0), at(i, j + 1)});
        else
          polygon({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  }
  // A cylinder of radius 1 and height 2 about z with `segments` sides and
  // two n-gon caps, outward.
  void cylinder(int segments) {
    auto at = [&](int j, double z) {
      const double f = 2 * kPi * (j % segments) / segments;
      return Vec3d(std::cos(f), std::sin(f), z);
    };
    std::vector<Vec3d> top, bottom;
    for (int j = 0; j < segments; ++j) {
      polygon({at(j, -1), at(j + 1, -1), at(j + 1, 1), at(j, 1)});
      top.push_back(at(j, 1));
      bottom.push_back(at(segments - j, -1));
    }
    polygon(top), polygon(bottom);
  }

  Mesh mesh() const { return build_mesh(soup); }
};

}  // namespace pmlab::test
