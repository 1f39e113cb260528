#include "accuracy/comparison.h"

#include <algorithm>
#include <cmath>

#include "accuracy/reference_file.h"
#include "base/error.h"
#include "base/image.h"
#include "photon/estimate_file.h"

namespace pmlab {

namespace {

bool same(double a, double b, double scale) {
  return std::fabs(a - b) <= 1e-6 * scale;  // reformatting, not another point
}

bool same_point(const QueryFields& e, const QueryFields& r) {
  double scale = 1e-30;
  for (int c = 0; c < 3; ++c)
    scale = std::max({scale, std::fabs(e.position[c]), std::fabs(r.position[c])});
  bool match = e.face == r.face;
  for (int c = 0; c < 3; ++c) match = match && same(e.position[c], r.position[c], scale);
  if (e.normal && r.normal) {
    // The same side: a back-side query is another question about the point.
    double dot = 0, ee = 0, rr = 0;
    for (int c = 0; c < 3; ++c) {
      const double a = (*e.normal)[c], b = (*r.normal)[c];
      dot += a * b, ee += a * a, rr += b * b;
    }
    match = match && dot > 0.999 * std::sqrt(ee * rr);
  }
  return match;
}

}  // namespace

std::vector<ErrorPoint> compare_csv_files(const std::string& e_path, const std::string& r_path) {
  EstimateReader e(e_path);
  ReferenceReader r(r_path);
  std::vector<ErrorPoint> points;
  EstimateRow er;
  ReferenceRow rr;
  for (;;) {
    const bool more_e = e.next(er), more_r = r.next(rr);
    if (!more_e && !more_r) break;
    if (more_e != more_r) {
      const std::string& longer = more_e ? e_path : r_path;
      const std::string& shorter = more_e ? r_path : e_path;
      throw InputError(located(
          longer, more_e ? er.point.line : rr.point.line,
          "row " + std::to_string(points.size() + 1) + " has no match: " + shorter + " has " +
              std::to_string(points.size()) + " rows (rows are matched by position)"));
    }
    if (!same_point(er.point, rr.point))
      throw InputError(located(e_path, er.point.line,
                               "point differs from " + r_path + ":" +
                                   std::to_string(rr.point.line) + " (" + er.point.text + " vs " +
                                   rr.point.text + ")"));
    ErrorPoint p;
    p.estimate = er.irradiance;
    p.reference = rr.value;
    p.reference_se = rr.se;
    if (rr.point.region)
      p.region = *rr.point.region;
    else if (er.point.region)
      p.region = *er.point.region;
    points.push_back(std::move(p));
  }
  if (points.empty()) throw InputError(e_path + " and " + r_path + ": no rows to compare");
  return points;
}

std::vector<ErrorPoint> compare_pfm_images(const std::string& e_path, const std::string& r_path) {
  const Image e = read_pfm(e_path), r = read_pfm(r_path);
  if (e.width != r.width || e.height != r.height)
    throw InputError(e_path + " is " + std::to_string(e.width) + " x " + std::to_string(e.height) +
                     ", " + r_path + " is " + std::to_string(r.width) + " x " +
                     std::to_string(r.height) + ": the images must be the same size");
  std::vector<ErrorPoint> points(e.pixels.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!r.pixels[i].isfinite())  // as a CSV reference's values must be
      throw InputError(r_path + ": pixel (" + std::to_string(i % size_t(r.width)) + ", " +
                       std::to_string(i / size_t(r.width)) + ") is not finite");
    points[i].estimate = e.pixels[i], points[i].reference = r.pixels[i];
  }
  return points;
}

}  // namespace pmlab
