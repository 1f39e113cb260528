// pmlab knn: the k nearest points of every query with one or more index back
// ends, in one process over the same points and queries: build time, query
// time, memory, search counts, and recall for approximate back ends.
//
// Query time: each query is timed on its own (steady_clock) inside a
// tbb::parallel_for that honours --threads, so mean and median are per-query
// latencies under that many concurrent threads (clock overhead, some tens of
// ns, included), not throughput.
//
// Recall: mean_recall (indexes/recall.h), the mean over queries of (found
// neighbours whose dist2 is at most the true k-th dist2) / (true neighbours),
// capped at 1, so that which of several tied points a back end returns does
// not matter; a query with no true neighbour (all beyond --max-dist) scores
// 1. The truth is the data set's ground truth (study/ground_truth.h), read
// from its disk cache or computed by brute force and stored there.
//
// Points and queries: random:N[:seed], photons:N[:seed] and surface:N[:seed]
// of --scene, or CSV files (study/dataset.h).
#include <unistd.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "base/atomic_file.h"
#include "base/error.h"
#include "base/memory_budget.h"
#include "base/points_csv.h"
#include "base/resident_memory.h"
#include "base/statistics.h"
#include "base/stopwatch.h"
#include "cli/cli_common.h"
#include "cli/integer_option.h"
#include "cli/pipeline.h"
#include "indexes/neighbours_csv.h"
#include "indexes/recall.h"
#include "indexes/registry.h"
#include "photon/photon.h"
#include "photon/photon_map_set.h"
#include "study/dataset.h"
#include "study/ground_truth.h"

namespace pmlab::cli {

namespace {

// Default seeds of random:N, different so that random points and queries differ.
constexpr uint64_t kPointsSeed = 1, kQueriesSeed = 2;

using Answers = std::vector<std::vector<Neighbor>>;

struct KnnArgs {
  std::vector<std::string> indexes;
  std::string points, queries, out, cache_dir;
  bool no_cache = false;
  SceneArgs scene;
  long k = 0;
  double max_dist = std::numeric_limits<double>::infinity();
  bool list = false;
  std::vector<std::string> missing;  // of the flags a run needs
};

// What one back end measured.
struct Run {
  double build_s = 0, query_mean_s = 0, query_median_s = 0;
  double nodes_mean = 0, distances_mean = 0;  // per query
  Answers answers;                            // only when someone reads them
  std::optional<double> recall;
  std::optional<size_t> resident_bytes;  // what the build left resident (base/resident_memory.h)
};

struct Workload {
  const std::vector<Vec3f>& points;
  const std::vector<Vec3f>& queries;
  size_t k;  // already at most the number of points
  float r2max;
};

// Progress for a person at a terminal; quiet otherwise.
void progress(const std::string& message) {
  static const bool terminal = isatty(STDERR_FILENO);
  if (terminal) std::cerr << "knn: " << message << "\n";
}

void validate(const KnnArgs& a) {
  if (a.k < 1) throw UsageError("--k must be at least 1, got " + std::to_string(a.k));
  if (!(a.max_dist >= 0)) {
    std::ostringstream value;
    value << a.max_dist;
    throw UsageError("--max-dist must be a non-negative distance, got " + value.str());
  }
  if (!a.out.empty() && a.indexes.size() > 1)
    throw UsageError("--out takes the answers of one --index, got " +
                     std::to_string(a.indexes.size()));
}

Run run_index(PointIndex& index, const Workload& w, bool keep_answers) {
  progress("building " + index.spec());
  Run run;
  run.resident_bytes = resident_growth([&] {
    Stopwatch build;
    index.build(w.points.data(), w.points.size());
    run.build_s = build.seconds();
  });

  progress("querying " + index.spec());
  struct Scratch {
    std::vector<Neighbor> out;  // reused: no allocation inside the timed call
    QueryStats stats;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  std::vector<double> seconds(w.queries.size());
  if (keep_answers) run.answers.resize(w.queries.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, w.queries.size()), [&](const auto& range) {
    Scratch& s = scratch.local();
    for (size_t q = range.begin(); q != range.end(); ++q) {
      Stopwatch watch;
      index.knn(w.queries[q], w.k, w.r2max, s.out, s.stats);
      seconds[q] = watch.seconds();
      if (keep_answers) run.answers[q] = s.out;
    }
  });
  QueryStats stats;
  for (const Scratch& s : scratch) stats += s.stats;
  const double queries = double(w.queries.size());
  run.nodes_mean = double(stats.nodes_visited) / queries;
  run.distances_mean = double(stats.distances) / queries;
  double sum = 0;
  for (double t : seconds) sum += t;
  run.query_mean_s = sum / queries;
  run.query_median_s = median(std::move(seconds));
  return run;
}

// Bytes per point: its position and every index (each stays built until the
// report).
size_t bytes_per_point(const std::vector<std::unique_ptr<PointIndex>>& indexes) {
  double index_bytes = 0;
  for (const auto& index : indexes) index_bytes += index_bytes_per_point(index->spec());
  return sizeof(Vec3f) + size_t(std::ceil(index_bytes));
}

// Refuses (InputError, with the estimate) a run that cannot fit: the points
// and queries, every index, and the answers kept (the truth, each approximate
// back end's, --out's). n and queries are the counts, known from random:N,
// photons:N and surface:N before the points are made; traced_points and
// traced_queries add the tracer's photon record, alive until the positions
// are copied out (photons:N).
void check_knn_memory(const KnnArgs& a, const std::vector<std::unique_ptr<PointIndex>>& indexes,
                      size_t n, size_t queries, bool keep_single_answer, bool traced_points = false,
                      bool traced_queries = false) {
  size_t kept = keep_single_answer ? 1 : 0;
  bool need_truth = false;
  for (const auto& index : indexes) {
    kept += !index->exact();
    need_truth = need_truth || !index->exact();
  }
  kept += need_truth;
  const size_t k = std::min(size_t(a.k), n);
  const size_t per_point = bytes_per_point(indexes) + (traced_points ? sizeof(Photon) : 0);
  // Per query: its point, its time, and kept * (k neighbours and a vector).
  const size_t per_query =
      saturating_add(sizeof(Vec3f) + sizeof(double) + (traced_queries ? sizeof(Photon) : 0),
                     saturating_bytes(kept, saturating_add(saturating_bytes(k, sizeof(Neighbor)),
                                                           sizeof(std::vector<Neighbor>))));
  const size_t bytes =
      saturating_add(saturating_bytes(n, per_point), saturating_bytes(queries, per_query));
  check_memory(bytes, "--points " + a.points + " and --queries " + a.queries,
               std::to_string(n) + " points at " + std::to_string(per_point) +
                   " B with the indexes, " + std::to_string(queries) + " queries at " +
                   std::to_string(per_query) + " B with " + std::to_string(kept) +
                   " answer sets of --k " + std::to_string(k));
}

std::string cache_dir(const KnnArgs& a) {
  if (a.no_cache) return "";
  return a.cache_dir.empty() ? default_ground_truth_cache_dir() : a.cache_dir;
}

// Runs every index, in the order given; an approximate one is scored against
// the ground truth (from the cache, or computed first), which `truth` receives.
std::vector<Run> run_all(std::vector<std::unique_ptr<PointIndex>>& indexes, const Workload& w,
                         bool keep_single_answer, const KnnArgs& a,
                         std::optional<GroundTruth>& truth) {
  std::vector<Run> runs(indexes.size());
  const bool need_truth =
      std::any_of(indexes.begin(), indexes.end(), [](const auto& i) { return !i->exact(); });
  if (need_truth) {
    progress("ground truth");
    TruthRequest request;
    request.maps = {{w.points.data(), w.points.size()}};
    request.queries = &w.queries;
    request.k = w.k;
    request.r2max = w.r2max;
    truth = ground_truth(request, cache_dir(a));
  }
  for (size_t i = 0; i < indexes.size(); ++i) {
    const bool approximate = !indexes[i]->exact();
    runs[i] = run_index(*indexes[i], w, keep_single_answer || approximate);
    if (approximate) {
      runs[i].recall = mean_recall(runs[i].answers, truth->answers);
      if (!keep_single_answer) Answers().swap(runs[i].answers);  // read no more
    }
  }
  return runs;
}

// A source as given, its kind, and the seed in force (null for a file).
Json source_json(const PointSource& s, uint64_t random_seed) {
  Json seed = nullptr;
  if (s.kind == SourceKind::random) seed = s.seed.value_or(random_seed);
  if (s.needs_scene()) seed = s.seed.value_or(default_source_seed(s.kind));
  return {{"source", s.text}, {"kind", source_kind_name(s.kind)}, {"seed", seed}};
}

Json null_or(bool known, double value) {
  return known ? Json(value) : Json(nullptr);
}

// `serialized`: the back end's searches ran one at a time (ANN) while
// --threads asked for more, so its query times are not concurrent ones.
Json result_json(const PointIndex& index, const Run& run, size_t threads) {
  return {
      {"index", index.name()},
      {"spec", index.spec()},
      {"build_s", run.build_s},
      {"query_mean_s", run.query_mean_s},
      {"query_median_s", run.query_median_s},
      {"memory_bytes", index.memory_bytes()},
      {"resident_bytes", run.resident_bytes ? Json(*run.resident_bytes) : Json(nullptr)},
      {"nodes_visited_mean", null_or(index.counts_nodes(), run.nodes_mean)},
      {"distances_mean", null_or(index.counts_distances(), run.distances_mean)},
      {"recall", run.recall ? Json(*run.recall) : Json(nullptr)},
      {"serialized", !index.concurrent() && threads > 1},
  };
}

std::string cell(const Json& v, double scale = 1) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return v.dump();
  std::ostringstream s;
  s << std::setprecision(6) << v.get<double>() * scale;
  return s.str();
}

void print_table(const Json& j) {
  std::ostream& os = std::cout;
  os << "n " << j["n"] << "  queries " << j["queries"] << "  k " << j["k"] << "  max_dist "
     << (j["max_dist"].is_null() ? "none" : cell(j["max_dist"])) << "  threads " << j["threads"]
     << "  load " << cell(j["time_s"]["load"]) << " s";
  if (!j["data"]["scene"].is_null()) os << "  scene " << j["data"]["scene"].get<std::string>();
  if (!j["truth"].is_null()) os << "  truth cache " << j["truth"]["cache"].get<std::string>();
  os << "\n";
  std::vector<std::vector<std::string>> rows = {{"spec", "build_s", "query_mean_us",
                                                 "query_median_us", "memory_bytes", "nodes/query",
                                                 "distances/query", "recall"}};
  for (const Json& r : j["results"])
    rows.push_back({cell(r["spec"]), cell(r["build_s"]), cell(r["query_mean_s"], 1e6),
                    cell(r["query_median_s"], 1e6), cell(r["memory_bytes"]),
                    cell(r["nodes_visited_mean"]), cell(r["distances_mean"]), cell(r["recall"])});
  std::vector<size_t> width(rows[0].size(), 0);
  for (const auto& row : rows)
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size() + 2);
  for (const auto& row : rows) {
    for (size_t c = 0; c + 1 < row.size(); ++c)
      os << std::left << std::setw(int(width[c])) << row[c];
    os << row.back() << "\n";
  }
}

Json params_json(const std::vector<SpecParam>& params) {
  Json list = Json::array();
  for (const SpecParam& p : params)
    list.push_back({{"key", p.key}, {"type", p.type}, {"default", p.fallback}, {"doc", p.doc}});
  return list;
}

// --list: every registered back end, then each --index given (a plugin's
// path, say) that is not one of them by name.
void list_backends(const KnnArgs& a, const OutputArgs& out) {
  std::vector<std::string> specs;
  for (const IndexBackend& b : index_backends())
    if (!b.needs_params) specs.push_back(b.name);
  for (const std::string& spec : a.indexes)
    if (std::find(specs.begin(), specs.end(), spec) == specs.end()) specs.push_back(spec);
  Json list = Json::array();
  for (const std::string& spec : specs) {
    const BackendDescription d = describe_backend(spec);
    list.push_back({{"name", d.name},
                    {"spec", spec},
                    {"summary", d.summary},
                    {"library", d.library},
                    {"exact", d.exact},
                    {"concurrent", d.concurrent},
                    {"default", spec == MapSetParams{}.index},
                    {"build", params_json(d.build)},
                    {"query", params_json(d.query)}});
  }
  if (out.json) return print_json({{"command", "knn --list"}, {"backends", list}});
  std::ostream& os = std::cout;
  for (const Json& b : list) {
    os << b["spec"].get<std::string>() << "  ("
       << (b["exact"].get<bool>() ? "exact" : "approximate")
       << (b["concurrent"].get<bool>() ? "" : ", searches serialized") << "; "
       << b["library"].get<std::string>()
       << (b["default"].get<bool>() ? "; the default of irradiance, render and the scene sweep"
                                    : "")
       << ")\n  " << b["summary"].get<std::string>() << "\n";
    for (const char* role : {"build", "query"})
      for (const Json& p : b[role]) {
        os << "    " << std::left << std::setw(6) << role << std::setw(12)
           << p["key"].get<std::string>() + "=" + p["default"].get<std::string>() << "  "
           << p["type"].get<std::string>();
        if (!p["doc"].get<std::string>().empty()) os << ": " << p["doc"].get<std::string>();
        os << "\n";
      }
  }
}

void run(const KnnArgs& a, const OutputArgs& out) {
  if (a.list) return list_backends(a, out);
  for (const std::string& flag : a.missing) throw UsageError(flag + " is required (unless --list)");
  Stopwatch total;
  ThreadLimit limit(out.threads);
  validate(a);
  const PointSource point_source = parse_point_source(a.points);
  PointSource query_source = parse_point_source(a.queries);
  // Photons traced with the points' seed would be the points themselves.
  if (query_source.kind == SourceKind::photons && !query_source.seed)
    query_source.seed = kQueriesSeed;
  for (const auto& [flag, source] :
       {std::pair{"--points", &point_source},
        std::pair{"--queries", static_cast<const PointSource*>(&query_source)}})
    if (source->needs_scene() && a.scene.scene.empty())
      throw UsageError(std::string(flag) + " " + source->text + " needs --scene (the scene its " +
                       (source->kind == SourceKind::photons ? "photons are traced in"
                                                            : "surface points are drawn from") +
                       ")");
  const bool scene_needed = point_source.needs_scene() || query_source.needs_scene();
  if (!a.scene.scene.empty() && !scene_needed)
    print_warnings({"knn: --scene " + a.scene.scene +
                    " is not used: neither --points nor --queries is photons: or surface:"});
  std::vector<NamedPath> inputs = {{"--points", a.points}, {"--queries", a.queries}};
  if (scene_needed)
    for (const NamedPath& p : scene_inputs(a.scene)) inputs.push_back(p);
  check_outputs_are_not_inputs({{"--out", a.out}}, inputs);
  std::vector<std::unique_ptr<PointIndex>> indexes;
  for (const std::string& spec : a.indexes) indexes.push_back(make_index(spec));
  // Opened before the work so that an unwritable path fails at once.
  std::optional<AtomicFile> file;
  if (!a.out.empty()) file.emplace(a.out);

  Stopwatch load;
  // A generated source is checked before its points are made (and before
  // the scene is loaded), a file once read.
  if (point_source.n || query_source.n)
    check_knn_memory(a, indexes, point_source.n, query_source.n, file.has_value(),
                     point_source.kind == SourceKind::photons,
                     query_source.kind == SourceKind::photons);
  std::unique_ptr<DataScene> scene;
  if (scene_needed) {
    scene = load_data_scene(a.scene.scene, a.scene.options());
    print_warnings(scene->scene.warnings);
  }
  // A photon's record lives beside the points until the trace is copied out.
  const std::vector<Vec3f> points = load_point_source(
      point_source, kPointsSeed, scene.get(), bytes_per_point(indexes), "--points " + a.points);
  const std::vector<Vec3f> queries = load_point_source(query_source, kQueriesSeed, scene.get(),
                                                       sizeof(Vec3f), "--queries " + a.queries);
  const double load_s = load.seconds();
  check_knn_memory(a, indexes, points.size(), queries.size(), file.has_value());
  if (size_t(a.k) > points.size())
    print_warnings({"knn: k = " + std::to_string(a.k) + " > " + std::to_string(points.size()) +
                    " points: every query returns them all"});

  // Clamping k keeps back ends from reserving room for more than n answers.
  const Workload w{points, queries, std::min(size_t(a.k), points.size()),
                   float(a.max_dist * a.max_dist)};
  std::optional<GroundTruth> truth;
  std::vector<Run> runs = run_all(indexes, w, file.has_value(), a, truth);
  if (file) {
    write_neighbours_csv(file->stream(), runs.front().answers);
    file->commit();
  }

  Json results = Json::array();
  for (size_t i = 0; i < indexes.size(); ++i)
    results.push_back(result_json(*indexes[i], runs[i], limit.threads()));
  Json j;
  j["command"] = "knn";
  j["threads"] = limit.threads();
  j["n"] = points.size();
  j["queries"] = queries.size();
  j["k"] = a.k;
  j["max_dist"] = std::isinf(a.max_dist) ? Json(nullptr) : Json(a.max_dist);
  j["data"] = {{"points", source_json(point_source, kPointsSeed)},
               {"queries", source_json(query_source, kQueriesSeed)},
               {"scene", scene ? Json(scene->scene.source) : Json(nullptr)}};
  j["truth"] = truth ? Json{{"cache", cache_status_name(truth->status)},
                            {"path", truth->path.empty() ? Json(nullptr) : Json(truth->path)},
                            {"k", truth->cached_k}}
                     : Json(nullptr);
  j["time_s"] = {{"load", load_s}, {"total", total.seconds()}};
  j["results"] = std::move(results);
  if (out.json) return print_json(j);
  print_table(j);
}

std::string backends_help() {
  std::string s = "Index back ends (--index NAME[:key=value,...]):\n";
  for (const IndexBackend& b : index_backends()) {
    std::ostringstream line;
    line << "  " << std::left << std::setw(14) << b.name << b.summary << "\n";
    s += line.str();
  }
  return s;
}

}  // namespace

void add_knn_command(CLI::App& app) {
  auto args = std::make_shared<KnnArgs>();
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "knn", "k nearest neighbours with one or more index back ends: time, memory, recall");
  cmd->add_option(
      "--index", args->indexes,
      "Back end spec, e.g. brute, nanoflann:leaf=20 (repeatable: all answer the same "
      "queries; approximate ones get a recall against the brute-force ground truth, cached)");
  cmd->add_option("--points", args->points,
                  "Points: a CSV file with x,y,z columns, random:N[:seed] (uniform in the unit "
                  "cube, seed 1 by default), photons:N[:seed] (the first N stored photons of "
                  "--scene, traced as pmlab trace traces them, seed 1 by default) or "
                  "surface:N[:seed] (points on --scene's surfaces drawn as the scene sweep's "
                  "queries, seed 7 by default); scene points are in its recentred mesh frame");
  cmd->add_option("--queries", args->queries,
                  "Query points: as --points (random: and photons: seed 2 by default, so that "
                  "queries are not the points)");
  add_integer_option(*cmd, "--k", args->k, "Neighbours per query (at least 1)");
  cmd->add_flag("--list", args->list,
                "List the back ends (and each --index given, e.g. a plugin): exact or not, "
                "library, build and query parameters with their defaults; nothing is run");
  cmd->add_option("--max-dist", args->max_dist, "Search radius in scene units (inf: none)");
  cmd->add_option("--out", args->out,
                  "Write the neighbours CSV (query,rank,id,dist2) here; one --index only");
  cmd->add_flag("--no-cache", args->no_cache,
                "Neither read nor write the ground-truth cache (approximate back ends' truth)");
  cmd->add_option("--cache-dir", args->cache_dir,
                  "The ground-truth cache directory (default: $XDG_CACHE_HOME/pmlab/ground-truth, "
                  "else $HOME/.cache/pmlab/ground-truth)");
  add_scene_args(*cmd, args->scene, false);
  add_output_args(*cmd, *out);
  cmd->footer(backends_help());
  cmd->callback([args, out, cmd] {
    for (const char* flag : {"--index", "--points", "--queries", "--k"})
      if (cmd->count(flag) == 0) args->missing.push_back(flag);
    run(*args, *out);
  });
}

}  // namespace pmlab::cli
