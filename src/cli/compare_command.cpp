// pmlab compare: how far an estimate is from a reference (src/error_metrics.h),
// over all points and per region. Two CSV files matched row by row (an
// irradiance CSV, and a reference CSV with standard errors), or two PFM
// images matched pixel by pixel (standard error 0, no regions).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include "accuracy/error_metrics.h"
#include "base/csv.h"
#include "base/error.h"
#include "base/image.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"

namespace pmlab::cli {

namespace {

struct CompareArgs {
  std::string estimate, reference;
};

// The columns both files must agree on, and the values of one of them.
struct Columns {
  size_t x, y, z, face;
  std::optional<size_t> n[3];  // the normal, when the file has one: the side asked about
  size_t value[3];
  std::optional<size_t> se[3];

  Columns(const CsvReader& csv, bool with_se)
      : x(csv.column("x")), y(csv.column("y")), z(csv.column("z")), face(csv.column("face")) {
    n[0] = csv.find_column("nx"), n[1] = csv.find_column("ny"), n[2] = csv.find_column("nz");
    const char* const names[3][2] = {{"e_r", "se_r"}, {"e_g", "se_g"}, {"e_b", "se_b"}};
    for (int c = 0; c < 3; ++c) {
      value[c] = csv.column(names[c][0]);
      if (with_se) se[c] = csv.column(names[c][1]);
    }
  }
};

// A value as float, the type the metrics score. A reference value must be
// finite and a standard error >= 0; an estimate may be anything (counted).
float channel(const CsvReader& csv, size_t col, bool reference, bool se) {
  const double v = reference ? csv.number(col) : csv.any_number(col);
  const auto fail = [&](const std::string& what) {
    throw InputError(
        located(csv.path(), csv.line(),
                "column '" + csv.columns()[col] + "': " + what + ": " + csv.text(col)));
  };
  if (reference && !std::isfinite(float(v))) fail("outside float range");
  if (se && v < 0) fail("a standard error must be >= 0");
  return float(v);
}

bool same(double a, double b, double scale) {
  return std::fabs(a - b) <= 1e-6 * scale;  // reformatting, not another point
}

std::string point_text(const CsvReader& csv, const Columns& c) {
  std::string t =
      csv.text(c.x) + "," + csv.text(c.y) + "," + csv.text(c.z) + " face " + csv.text(c.face);
  if (c.n[0] && c.n[1] && c.n[2])
    t += " normal " + csv.text(*c.n[0]) + "," + csv.text(*c.n[1]) + "," + csv.text(*c.n[2]);
  return t;
}

// Rows matched by position: the same count and, row by row, the same point
// and face. Region from R's `region` column, else E's, else none.
std::vector<ErrorPoint> read_csv_pair(const std::string& e_path, const std::string& r_path) {
  CsvReader e(e_path), r(r_path);
  const Columns ec(e, false), rc(r, true);
  const CsvReader* region_csv = r.find_column("region")   ? &r
                                : e.find_column("region") ? &e
                                                          : nullptr;
  const size_t region_col = region_csv ? *region_csv->find_column("region") : 0;

  std::vector<ErrorPoint> points;
  for (;;) {
    const bool more_e = e.next(), more_r = r.next();
    if (!more_e && !more_r) break;
    if (more_e != more_r) {
      const CsvReader& longer = more_e ? e : r;
      const CsvReader& shorter = more_e ? r : e;
      throw InputError(located(
          longer.path(), longer.line(),
          "row " + std::to_string(points.size() + 1) + " has no match: " + shorter.path() +
              " has " + std::to_string(points.size()) + " rows (rows are matched by position)"));
    }
    const double ep[3] = {e.number(ec.x), e.number(ec.y), e.number(ec.z)};
    const double rp[3] = {r.number(rc.x), r.number(rc.y), r.number(rc.z)};
    double scale = 1e-30;
    for (int c = 0; c < 3; ++c) scale = std::max({scale, std::fabs(ep[c]), std::fabs(rp[c])});
    bool match = e.integer(ec.face) == r.integer(rc.face);
    for (int c = 0; c < 3; ++c) match = match && same(ep[c], rp[c], scale);
    if (ec.n[0] && ec.n[1] && ec.n[2] && rc.n[0] && rc.n[1] && rc.n[2]) {
      // The same side: a back-side query is another question about the point.
      double dot = 0, ee = 0, rr = 0;
      for (int c = 0; c < 3; ++c) {
        const double a = e.number(*ec.n[c]), b = r.number(*rc.n[c]);
        dot += a * b, ee += a * a, rr += b * b;
      }
      match = match && dot > 0.999 * std::sqrt(ee * rr);
    }
    if (!match)
      throw InputError(located(e_path, e.line(),
                               "point differs from " + r_path + ":" + std::to_string(r.line()) +
                                   " (" + point_text(e, ec) + " vs " + point_text(r, rc) + ")"));
    ErrorPoint p;
    float v[3], rv[3], se[3];
    for (int c = 0; c < 3; ++c) {
      v[c] = channel(e, ec.value[c], false, false);
      rv[c] = channel(r, rc.value[c], true, false);
      se[c] = channel(r, *rc.se[c], true, true);
    }
    p.estimate = {v[0], v[1], v[2]};
    p.reference = {rv[0], rv[1], rv[2]};
    p.reference_se = {se[0], se[1], se[2]};
    if (region_csv) p.region = region_csv->text(region_col);
    points.push_back(std::move(p));
  }
  if (points.empty()) throw InputError(e_path + " and " + r_path + ": no rows to compare");
  return points;
}

bool is_pfm(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".pfm";
}

// Pixel by pixel, the reference exact (se 0), no regions.
std::vector<ErrorPoint> read_image_pair(const std::string& e_path, const std::string& r_path) {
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

Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json metrics_json(const ErrorMetrics& m) {
  return {{"points", m.points},
          {"nan", m.nan},
          {"inf", m.inf},
          {"negative", m.negative},
          {"scored", m.scored},
          {"reference_mean", number(m.reference_mean)},
          {"rmse", number(m.rmse)},
          {"rmse_corrected", number(m.rmse_corrected)},
          {"rel_rmse", number(m.rel_rmse)},
          {"bias", number(m.bias)},
          {"rel_bias", number(m.rel_bias)},
          {"bias_se", number(m.bias_se)},
          {"p95_rel", number(m.p95_rel)},
          {"p95_excluded", m.p95_excluded},
          {"reference_se_rms", number(m.reference_se_rms)},
          {"rmse_reference_limited", m.rmse_reference_limited},
          {"bias_reference_limited", m.bias_reference_limited},
          {"p95_reference_limited", m.p95_reference_limited}};
}

std::string figure(double v, bool limited) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g%s", v, limited ? "*" : "");
  return buf;
}

// One row per region, a * on each reference-limited figure and a footnote
// saying why.
void print_table(std::ostream& os, const std::vector<std::pair<std::string, ErrorMetrics>>& rows) {
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %8s %11s %11s %11s %11s %11s %s\n", "region", "points",
                "rmse", "rel_rmse", "bias", "rel_bias", "p95_rel", "nan/inf/neg");
  os << "luminance error against the reference\n" << line;
  std::vector<std::string> notes;
  for (const auto& [region, m] : rows) {
    std::snprintf(line, sizeof line, "%-10s %8zu %11s %11s %11s %11s %11s %zu/%zu/%zu\n",
                  region.c_str(), m.points, figure(m.rmse, m.rmse_reference_limited).c_str(),
                  figure(m.rel_rmse, m.rmse_reference_limited).c_str(),
                  figure(m.bias, m.bias_reference_limited).c_str(),
                  figure(m.rel_bias, m.bias_reference_limited).c_str(),
                  figure(m.p95_rel, m.p95_reference_limited).c_str(), m.nan, m.inf, m.negative);
    os << line;
    if (m.rmse_reference_limited)
      notes.push_back(region + ": rmse* - the reference's noise (mean se^2 " +
                      figure(m.reference_se_rms * m.reference_se_rms, false) + ") is > 10 % of " +
                      "the measured MSE " + figure(m.rmse * m.rmse, false) +
                      "; rmse_corrected = " + figure(m.rmse_corrected, false));
    if (m.bias_reference_limited)
      notes.push_back(region + ": bias* - |bias| < 2 bias_se (" + figure(m.bias_se, false) +
                      "): not distinguishable from 0 with this reference");
    if (m.p95_reference_limited)
      notes.push_back(region + ": p95_rel* - the reference's own p95 relative error is > 10 % " +
                      "of p95_rel");
  }
  for (const std::string& n : notes) os << n << "\n";
}

void run(const CompareArgs& a, const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  const bool images = is_pfm(a.estimate);
  if (images != is_pfm(a.reference))
    throw UsageError("--estimate and --reference must both be CSV files or both .pfm images");
  const std::vector<ErrorPoint> points =
      images ? read_image_pair(a.estimate, a.reference) : read_csv_pair(a.estimate, a.reference);
  const double load_s = total.seconds();
  const auto rows = error_metrics_by_region(points);

  Json regions = Json::object();
  for (size_t i = 1; i < rows.size(); ++i) regions[rows[i].first] = metrics_json(rows[i].second);
  Json j;
  j["command"] = "compare";
  j["threads"] = limit.threads();
  j["estimate"] = a.estimate;
  j["reference"] = a.reference;
  j["metric"] = "luminance";
  j["all"] = metrics_json(rows[0].second);
  j["regions"] = regions;
  j["time_s"] = {{"load", load_s}, {"total", total.seconds()}};
  print_table(out.json ? std::cerr : std::cout, rows);
  if (out.json) print_json(j);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Error of an estimate against a reference, over all points and per region");
  cmd->add_option("--estimate", args->estimate,
                  "Irradiance CSV (query columns + e_r,e_g,e_b), or a .pfm image")
      ->required();
  cmd->add_option("--reference", args->reference,
                  "Reference CSV (query columns + e_r,e_g,e_b,se_r,se_g,se_b), or a .pfm image")
      ->required();
  add_output_args(*cmd, *out);
  cmd->callback([args, out] { run(*args, *out); });
}

}  // namespace pmlab::cli
