// pmlab stats: whether two result sets of `pmlab sweep` differ, timing by
// timing, from the raw repetitions (<timing>_reps_s): the ratio of medians
// with a bootstrap 95 % interval, the Mann-Whitney U test's p-value and a
// verdict (base/statistics.h). Two CSVs (two revisions or machines): rows
// matched by all their parameters, B against A. One CSV: the values of one
// parameter (--by, default index) are the sides, each against --baseline
// over the rows equal in every other parameter.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "base/error.h"
#include "base/statistics.h"
#include "cli/cli_common.h"
#include "study/sweep.h"

namespace pmlab::cli {

namespace {

struct StatsArgs {
  std::vector<std::string> files;
  std::string by = "index";
  std::string baseline;
  std::vector<std::string> timings;
  bool json = false;
};

// One row of a side: its file and row.
struct RowRef {
  const SweepCsv* csv = nullptr;
  const SweepCsvRow* row = nullptr;
};

struct Pair {
  RowRef a, b;
  size_t timing = 0;
  SampleComparison result;
};

// A point's parameters as one key, without `skip` and without repetitions
// (every kind's first parameter: how many samples, not what was measured,
// so that a run of 9 matches one of 5).
std::string key_of(const std::vector<std::string>& params, size_t skip = size_t(-1)) {
  std::string k;
  for (size_t i = 1; i < params.size(); ++i)
    if (i != skip) k += params[i] + '\x1f';
  return k;
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

// The rows of a CSV by their parameters; InputError for a point held twice
// (its repetitions would be two samples of one side).
std::map<std::string, const SweepCsvRow*> by_key(const SweepCsv& csv, size_t skip = size_t(-1)) {
  std::map<std::string, const SweepCsvRow*> rows;
  for (const SweepCsvRow& r : csv.rows) {
    const auto [it, fresh] = rows.emplace(key_of(r.params, skip), &r);
    if (!fresh)
      throw InputError(located(csv.path, r.line,
                               "the same point as line " + std::to_string(it->second->line) +
                                   ": one side of a comparison must be one row"));
  }
  return rows;
}

Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json params_json(const SweepCsv& csv, const SweepCsvRow& row) {
  Json j = Json::object();
  for (size_t i = 0; i < csv.params.size(); ++i) j[csv.params[i]] = row.params[i];
  return j;
}

std::string fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// The parameters whose value differs between rows (the others are printed
// once, above the table).
std::vector<size_t> varying(const SweepCsv& csv, const std::vector<Pair>& pairs) {
  std::vector<size_t> out;
  for (size_t i = 0; i < csv.params.size(); ++i) {
    std::set<std::string> seen;
    for (const Pair& p : pairs) seen.insert(p.a.row->params[i]), seen.insert(p.b.row->params[i]);
    if (seen.size() > 1) out.push_back(i);
  }
  return out;
}

void print_table(std::ostream& os, const SweepCsv& a, const std::vector<Pair>& pairs,
                 const std::string& by, bool two_files) {
  const std::vector<size_t> vary = varying(a, pairs);
  std::vector<std::string> fixed;
  for (size_t i = 0; i < a.params.size(); ++i)
    if (std::find(vary.begin(), vary.end(), i) == vary.end() && !pairs.empty())
      fixed.push_back(a.params[i] + "=" + pairs[0].a.row->params[i]);
  if (!fixed.empty()) os << "every row: " << join(fixed) << "\n";
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> head;
  for (size_t i : vary) {
    if (two_files || a.params[i] != by) head.push_back(a.params[i]);
  }
  if (!two_files) head.push_back(by + " (A -> B)");
  for (const char* h : {"timing", "n A/B", "median A", "median B", "B/A [95 % CI]", "p", "verdict"})
    head.push_back(h);
  table.push_back(head);
  size_t by_col = 0;
  for (size_t i = 0; i < a.params.size(); ++i)
    if (a.params[i] == by) by_col = i;
  for (const Pair& p : pairs) {
    std::vector<std::string> r;
    for (size_t i : vary)
      if (two_files || a.params[i] != by) r.push_back(p.a.row->params[i]);
    if (!two_files) r.push_back(p.a.row->params[by_col] + " -> " + p.b.row->params[by_col]);
    const SampleComparison& c = p.result;
    r.push_back(a.timings[p.timing]);
    r.push_back(std::to_string(c.n_a) + "/" + std::to_string(c.n_b));
    r.push_back(fmt("%.4g s", c.median_a));
    r.push_back(fmt("%.4g s", c.median_b));
    r.push_back(fmt("%.4g", c.ratio.ratio) + " [" + fmt("%.4g", c.ratio.low) + ", " +
                fmt("%.4g", c.ratio.high) + "]");
    r.push_back(fmt("%.3g", c.u.p));
    r.push_back(verdict_text(c.verdict));
    table.push_back(std::move(r));
  }
  std::vector<size_t> width(head.size(), 0);
  for (const auto& r : table)
    for (size_t i = 0; i < r.size(); ++i) width[i] = std::max(width[i], r[i].size());
  for (const auto& r : table) {
    std::string line;
    for (size_t i = 0; i < r.size(); ++i)
      line += r[i] + (i + 1 < r.size() ? std::string(width[i] - r[i].size() + 2, ' ') : "");
    os << line << "\n";
  }
}

void run(const StatsArgs& args) {
  const bool two_files = args.files.size() == 2;
  const SweepCsv a = read_sweep_csv(args.files[0]);
  std::optional<SweepCsv> b_csv;
  if (two_files) {
    b_csv = read_sweep_csv(args.files[1]);
    if (b_csv->kind != a.kind)
      throw InputError(args.files[0] + " is a sweep CSV of kind " + a.kind + ", " + args.files[1] +
                       " of kind " + b_csv->kind + ": compare CSVs of one kind");
  }
  // The timings compared: those asked for, else every one.
  std::vector<size_t> timings;
  for (const std::string& t : args.timings) {
    const auto it = std::find(a.timings.begin(), a.timings.end(), t);
    if (it == a.timings.end())
      throw UsageError("--timing " + t + ": not a timing of the " + a.kind +
                       " kind (its timings: " + join(a.timings) + ")");
    timings.push_back(size_t(it - a.timings.begin()));
  }
  if (args.timings.empty())
    for (size_t t = 0; t < a.timings.size(); ++t) timings.push_back(t);

  std::vector<std::pair<RowRef, RowRef>> matched;
  std::vector<RowRef> unmatched;
  std::string baseline;
  if (two_files) {
    if (!args.baseline.empty())
      throw UsageError("--baseline: for one CSV (its --by values); with two, A is the first");
    const auto rows_b = by_key(*b_csv);
    std::set<std::string> used;
    by_key(a);  // a point twice in A is refused too
    for (const SweepCsvRow& r : a.rows) {
      const auto it = rows_b.find(key_of(r.params));
      if (it == rows_b.end()) {
        unmatched.push_back({&a, &r});
        continue;
      }
      used.insert(it->first);
      matched.push_back({{&a, &r}, {&*b_csv, it->second}});
    }
    for (const SweepCsvRow& r : b_csv->rows)
      if (!used.count(key_of(r.params))) unmatched.push_back({&*b_csv, &r});
  } else {
    const auto by_it = std::find(a.params.begin(), a.params.end(), args.by);
    if (by_it == a.params.end())
      throw UsageError("--by " + args.by + ": not a parameter of the " + a.kind +
                       " kind (its parameters: " + join(a.params) + ")");
    const size_t by = size_t(by_it - a.params.begin());
    std::vector<std::string> values;
    for (const SweepCsvRow& r : a.rows)
      if (std::find(values.begin(), values.end(), r.params[by]) == values.end())
        values.push_back(r.params[by]);
    baseline = args.baseline.empty() ? (values.empty() ? "" : values[0]) : args.baseline;
    if (!values.empty() && std::find(values.begin(), values.end(), baseline) == values.end())
      throw UsageError("--baseline " + baseline + ": no row of " + a.path + " has " + args.by +
                       " = " + baseline + " (its values: " + join(values) + ")");
    // The baseline's rows by their other parameters; every other row against one.
    std::map<std::string, const SweepCsvRow*> base;
    std::set<std::string> base_used;
    for (const SweepCsvRow& r : a.rows)
      if (r.params[by] == baseline) {
        const auto [it, fresh] = base.emplace(key_of(r.params, by), &r);
        if (!fresh)
          throw InputError(located(a.path, r.line,
                                   "the same point as line " + std::to_string(it->second->line) +
                                       ": one side of a comparison must be one row"));
      }
    by_key(a);  // a point twice is refused
    for (const SweepCsvRow& r : a.rows) {
      if (r.params[by] == baseline) continue;
      const auto it = base.find(key_of(r.params, by));
      if (it == base.end()) {
        unmatched.push_back({&a, &r});
        continue;
      }
      base_used.insert(it->first);
      matched.push_back({{&a, it->second}, {&a, &r}});
    }
    for (const SweepCsvRow& r : a.rows)
      if (r.params[by] == baseline && !base_used.count(key_of(r.params, by)))
        unmatched.push_back({&a, &r});
  }

  // Every matched pair and timing where either side has repetitions.
  std::vector<Pair> pairs;
  for (const auto& [ra, rb] : matched)
    for (size_t t : timings)
      if (!ra.row->repetitions[t].empty() || !rb.row->repetitions[t].empty())
        pairs.push_back({ra, rb, t, {}});
  // Each pair's bootstrap is seeded alone: the same numbers on any thread count.
  tbb::parallel_for(size_t(0), pairs.size(), [&](size_t i) {
    Pair& p = pairs[i];
    p.result = compare_samples(p.a.row->repetitions[p.timing], p.b.row->repetitions[p.timing]);
  });

  std::ostream& text = args.json ? std::cerr : std::cout;
  if (two_files)
    text << "A: " << a.path << "\nB: " << b_csv->path << "\n";
  else
    text << a.path << ": " << args.by << " = " << baseline << " (A) against each other value (B)\n";
  print_table(text, a, pairs, args.by, two_files);
  text << "B/A: the ratio of the medians, its 95 % interval a bootstrap of " << kBootstrapResamples
       << " resamples; p: the Mann-Whitney U test's, two-sided; "
       << "faster/slower when p < " << kAlpha << " (as Google Benchmark's compare.py) and the "
       << "interval excludes 1; no verdict under " << kMinRepetitions << " repetitions a side\n";
  if (pairs.empty()) text << "no rows matched: nothing compared\n";
  if (!unmatched.empty()) {
    text << unmatched.size() << (unmatched.size() == 1 ? " row" : " rows")
         << " without a counterpart:\n";
    for (const RowRef& u : unmatched) {
      std::vector<std::string> kv;
      for (size_t i = 0; i < u.csv->params.size(); ++i)
        kv.push_back(u.csv->params[i] + "=" + u.row->params[i]);
      text << "  " << located(u.csv->path, u.row->line, join(kv)) << "\n";
    }
  }
  if (!args.json) return;

  Json j;
  j["command"] = "stats";
  j["a"] = a.path;
  j["b"] = two_files ? Json(b_csv->path) : Json(nullptr);
  j["kind"] = a.kind;
  j["by"] = two_files ? Json(nullptr) : Json(args.by);
  j["baseline"] = two_files ? Json(nullptr) : Json(baseline);
  j["alpha"] = kAlpha;
  j["resamples"] = kBootstrapResamples;
  j["min_repetitions"] = kMinRepetitions;
  Json list = Json::array();
  for (const Pair& p : pairs) {
    const SampleComparison& c = p.result;
    list.push_back({{"params", params_json(a, *p.a.row)},
                    {"params_b", params_json(*p.b.csv, *p.b.row)},
                    {"line_a", p.a.row->line},
                    {"line_b", p.b.row->line},
                    {"timing", a.timings[p.timing]},
                    {"n_a", c.n_a},
                    {"n_b", c.n_b},
                    {"median_a_s", number(c.median_a)},
                    {"median_b_s", number(c.median_b)},
                    {"ratio", number(c.ratio.ratio)},
                    {"ratio_low", number(c.ratio.low)},
                    {"ratio_high", number(c.ratio.high)},
                    {"p", number(c.u.p)},
                    {"exact", c.u.exact},
                    {"verdict", verdict_text(c.verdict)}});
  }
  j["comparisons"] = list;
  Json un = Json::array();
  for (const RowRef& u : unmatched)
    un.push_back(
        {{"file", u.csv->path}, {"line", u.row->line}, {"params", params_json(*u.csv, *u.row)}});
  j["unmatched"] = un;
  print_json(j);
}

}  // namespace

void add_stats_command(CLI::App& app) {
  auto args = std::make_shared<StatsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "stats",
      "Whether two result sets of pmlab sweep differ: per timing, the ratio of medians with a "
      "bootstrap 95 % interval, a Mann-Whitney U p-value and a verdict");
  cmd->add_option("csv", args->files,
                  "A.csv [B.csv]: two sweep CSVs of one kind (rows matched by all their "
                  "parameters, B against A), or one (its --by values against --baseline)")
      ->required()
      ->expected(1, 2);
  cmd->add_option("--by", args->by,
                  "One CSV: the parameter whose values are compared, over the rows equal in "
                  "every other parameter");
  cmd->add_option("--baseline", args->baseline,
                  "One CSV: the --by value that is A (default: the first one in the file)");
  cmd->add_option("--timing", args->timings,
                  "A timing to compare (repeatable; default: every timing with repetitions)");
  cmd->add_flag("--json", args->json, "Print one JSON object on stdout; the table goes to stderr");
  cmd->callback([args] { run(*args); });
}

}  // namespace pmlab::cli
