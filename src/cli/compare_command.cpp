// pmlab compare: how far an estimate is from a reference
// (accuracy/error_metrics.h), over all points and per region. Two CSV files
// matched row by row (an irradiance CSV, and a reference CSV with standard
// errors), or two PFM images matched pixel by pixel (standard error 0, no
// regions): accuracy/comparison.h.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "accuracy/comparison.h"
#include "accuracy/error_metrics.h"
#include "base/error.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"

namespace pmlab::cli {

namespace {

struct CompareArgs {
  std::string estimate, reference;
};

bool is_pfm(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".pfm";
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
  const std::vector<ErrorPoint> points = images ? compare_pfm_images(a.estimate, a.reference)
                                                : compare_csv_files(a.estimate, a.reference);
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
