#include "study/sweep.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "base/atomic_file.h"
#include "base/csv.h"
#include "base/error.h"
#include "base/file_lock.h"
#include "base/statistics.h"
#include "base/stopwatch.h"

namespace pmlab {

namespace fs = std::filesystem;

const std::vector<std::string>& sweep_kinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> names;
    for (const SweepKindInfo& k : sweep_kind_registry()) names.push_back(k.name);
    return names;
  }();
  return kinds;
}

const SweepKindInfo& sweep_kind_info(const std::string& kind) {
  std::string known;
  for (const SweepKindInfo& k : sweep_kind_registry()) {
    if (k.name == kind) return k;
    known += (known.empty() ? "" : ", ") + k.name;
  }
  throw UsageError("unknown sweep kind '" + kind + "' (known: " + known + ")");
}

std::unique_ptr<SweepKind> make_sweep_kind(const std::string& kind) {
  return sweep_kind_info(kind).make();
}

const std::vector<ParamDef>& sweep_kind_params(const std::string& kind) {
  return make_sweep_kind(kind)->params();  // static: outlives the kind
}

std::optional<TimingSummary> summarize(std::vector<double> s) {
  if (s.empty()) return std::nullopt;
  TimingSummary t;
  t.min = *std::min_element(s.begin(), s.end());
  t.max = *std::max_element(s.begin(), s.end());
  t.median = median(std::move(s));
  return t;
}

namespace {

const std::vector<std::string> kEnvColumns = {
    "cpu",   "l1d",       "l2",  "l3",   "cache_source", "caches", "compiler",
    "flags", "libraries", "git", "date", "host",         "rank"};
// A timing's columns: median, min, max, and every repetition's seconds in
// order, joined by kRepSeparator (a cell is empty when the timing does not
// apply).
const char* const kTimingSuffixes[] = {"_median_s", "_min_s", "_max_s", "_reps_s"};

bool is_rank_column(const std::string& c) {
  return c == "host" || c == "rank";
}

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// The columns added with `pmlab stats` (issue 15), and those added with the
// ranks' sweep (issue 18).
bool is_new_column(const std::string& c) {
  return ends_with(c, "_reps_s") || c == "libraries" || is_rank_column(c);
}

// A value as the config would write it: k = 0, index = "x".
std::string toml_text(const ParamDef& def, const ParamValue& v) {
  if (v.none || def.type == ParamType::text) return "\"" + v.text + "\"";
  return v.text;
}

// What an error about parameter `param` of point p says with the config's
// key, file and line.
// A file's error names the file as the message of a file does ("key: PATH:
// cannot read ..."), a value's the value as the config writes it.
std::string point_message(const SweepConfig& config, const Params& p, const std::string& param,
                          const std::string& what, std::string detail, bool file = false) {
  const std::string at = " (point " + p.describe() + ")";
  for (size_t i = 0; i < p.defs().size(); ++i) {
    const ParamDef& d = p.defs()[i];
    if (param != (d.library.empty() ? d.name : d.library)) continue;
    const size_t start = detail.find_first_not_of(" :");
    detail = start == std::string::npos ? "" : detail.substr(start);
    const ParamValue& v = p.values()[i];
    const std::string value = file ? d.name + ": " + v.text : d.name + " = " + toml_text(d, v);
    return located(config.path, v.line, value + ": " + detail + at);
  }
  return located(config.path, 0, what + at);
}

// Calls f, a ParamError becoming a UsageError (a ParamInputError an
// InputError) that names the config's key, file and line; with add_point,
// another error gains the point too.
template <class F>
auto for_point(const SweepConfig& config, const Params& p, bool add_point, F&& f) {
  try {
    return f();
  } catch (const ParamError& e) {
    throw UsageError(point_message(config, p, e.param(), e.what(), e.detail()));
  } catch (const ParamInputError& e) {
    throw InputError(point_message(config, p, e.param(), e.what(), e.detail(), true));
  } catch (const UsageError& e) {
    if (!add_point) throw;
    throw UsageError(e.what() + (" (point " + p.describe() + ")"));
  } catch (const InputError& e) {
    if (!add_point) throw;
    throw InputError(e.what() + (" (point " + p.describe() + ")"));
  }
}

std::string number_cell(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::vector<std::string> env_cells(const Environment& e) {
  return {e.cpu_model,
          std::to_string(e.cache_bytes(1)),
          std::to_string(e.cache_bytes(2)),
          std::to_string(e.cache_bytes(3)),
          e.cache_source,
          describe_caches(e.caches),
          e.compiler,
          e.flags,
          e.libraries,
          e.git_revision,
          e.date,
          e.host,
          std::to_string(e.rank)};
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + csv_field(cells[i]);
  return line + "\n";
}

// Key of a point in the CSV: its parameter texts.
std::string key_of(const std::vector<std::string>& texts) {
  std::string k;
  for (const std::string& t : texts) k += t + '\x1f';
  return k;
}

std::string key_of(const Params& p) {
  std::vector<std::string> t;
  for (const ParamValue& v : p.values()) t.push_back(v.none ? "" : v.text);
  return key_of(t);
}

// An appended file whose rows go out in one write() each, so a kill leaves
// at most the last row cut (resume drops it).
class RowWriter {
 public:
  explicit RowWriter(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  }
  ~RowWriter() { ::close(fd_); }
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;
  void write(const std::string& row) {
    size_t done = 0;
    while (done < row.size()) {
      const ssize_t n = ::write(fd_, row.data() + done, row.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw InputError(path_ + ": write failed (" + std::strerror(errno) + ")");
      done += size_t(n);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
};

// Where a CSV's complete lines end, and the number of its last line when
// that lacks its newline (a row cut by a kill), else 0.
struct CsvEnd {
  uintmax_t complete = 0;
  long cut_line = 0;
};

CsvEnd csv_end(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read (" + std::strerror(errno) + ")");
  CsvEnd end;
  uintmax_t size = 0;
  long newlines = 0;
  std::vector<char> buf(size_t(1) << 16);
  while (in.read(buf.data(), std::streamsize(buf.size())) || in.gcount() > 0) {
    const size_t n = size_t(in.gcount());
    for (size_t i = 0; i < n; ++i)
      if (buf[i] == '\n') ++newlines, end.complete = size + i + 1;
    size += n;
  }
  if (in.bad()) throw InputError(path + ": read error");
  if (size > end.complete) end.cut_line = newlines + 1;
  return end;
}

// A CSV header of a sweep written before the per-repetition columns
// (<timing>_reps_s) and `libraries` existed: the columns of today's header
// without those.
std::vector<std::string> header_without_raw_columns(const std::vector<std::string>& header) {
  std::vector<std::string> old;
  for (const std::string& c : header)
    if (!is_new_column(c)) old.push_back(c);
  return old;
}

// A header of a sweep written before the host and rank columns: today's
// without them.
std::vector<std::string> header_without_rank_columns(const std::vector<std::string>& header) {
  std::vector<std::string> old;
  for (const std::string& c : header)
    if (!is_rank_column(c)) old.push_back(c);
  return old;
}

// UsageError saying how a CSV's header (got) differs from this sweep's
// (want): written by a pmlab before the raw-time columns, or another
// config's or kind's, naming the columns it lacks and those it has extra.
[[noreturn]] void header_mismatch(const std::string& path, const std::vector<std::string>& got,
                                  const std::vector<std::string>& want) {
  if (got == header_without_raw_columns(want))
    throw UsageError(path +
                     ":1: the CSV predates the per-repetition timing columns (<timing>_reps_s) "
                     "and `libraries`, which this sweep writes: its rows cannot be resumed "
                     "(they lack the raw times): move the file away, or remove it to re-run the "
                     "sweep from scratch");
  if (got == header_without_rank_columns(want))
    throw UsageError(path +
                     ":1: the CSV predates the host and rank columns, which this sweep writes: "
                     "its rows cannot be resumed into it: move the file away (its rows stay "
                     "readable by `pmlab stats`), or remove it to re-run the sweep from scratch");
  auto absent = [](const std::vector<std::string>& from, const std::vector<std::string>& in) {
    std::string list;
    for (const std::string& c : from)
      if (std::find(in.begin(), in.end(), c) == in.end()) list += (list.empty() ? "" : ", ") + c;
    return list;
  };
  const std::string lacks = absent(want, got), extra = absent(got, want);
  std::string how;
  if (!lacks.empty()) how += "it lacks " + lacks;
  if (!extra.empty()) how += (how.empty() ? "it has " : "; it has ") + extra + ", not this sweep's";
  if (how.empty()) how = "the same columns in another order";
  throw UsageError(path +
                   ":1: the header differs from this sweep's (another config or kind, or "
                   "another pmlab revision?): " +
                   how + ": use another --out or remove the file");
}

// The parameter keys of the rows already in the CSV, their count in rows;
// line cut_line (a row cut by a kill, 0: none) is neither read nor counted.
// With resume, a point found twice (two sweeps that wrote the file at once)
// is an InputError naming both lines: resuming would keep both rows.
std::set<std::string> existing_keys(const std::string& path, const std::vector<std::string>& header,
                                    size_t param_columns, bool resume, long cut_line,
                                    size_t& rows) {
  std::map<std::string, long> keys;  // the line of each
  CsvReader csv(path);
  if (csv.columns() != header) header_mismatch(path, csv.columns(), header);
  for (;;) {
    try {
      if (!csv.next()) break;
    } catch (const InputError&) {
      if (cut_line > 0 && csv.line() == cut_line) break;  // a cut row may not parse
      throw;
    }
    if (csv.line() == cut_line) break;
    std::vector<std::string> t;
    for (size_t c = 0; c < param_columns; ++c) t.push_back(csv.text(c));
    const auto [it, fresh] = keys.emplace(key_of(t), csv.line());
    if (!fresh && resume)
      throw InputError(located(path, csv.line(),
                               "the same point as line " + std::to_string(it->second) +
                                   " (the CSV holds a point twice: written by two sweeps at "
                                   "once?): remove the duplicate rows, or the file, to resume"));
    ++rows;
  }
  std::set<std::string> out;
  for (auto& [k, line] : keys) out.insert(out.end(), k);
  return out;
}

}  // namespace

std::vector<std::string> sweep_columns(const SweepKind& kind) {
  std::vector<std::string> cols;
  for (const ParamDef& d : kind.params()) cols.push_back(d.name);
  for (const ColumnDef& t : kind.timings())
    for (const char* s : kTimingSuffixes) cols.push_back(t.name + s);
  for (const ColumnDef& f : kind.figures()) cols.push_back(f.name);
  cols.insert(cols.end(), kEnvColumns.begin(), kEnvColumns.end());
  return cols;
}

const std::vector<std::string>& sweep_environment_columns() {
  return kEnvColumns;
}

namespace {

// The values of a <timing>_reps_s cell; InputError naming line and column.
std::vector<double> repetition_values(const CsvReader& csv, size_t col) {
  std::vector<double> values;
  const std::string& text = csv.text(col);
  if (text.empty()) return values;
  size_t start = 0;
  for (;;) {
    const size_t end = text.find(kRepSeparator, start);
    const std::string item = text.substr(start, end == std::string::npos ? end : end - start);
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || errno == ERANGE || !std::isfinite(v) || v < 0)
      throw InputError(located(csv.path(), csv.line(),
                               csv.columns()[col] + ": '" + item +
                                   "' is not a time in seconds (expected seconds joined by '" +
                                   kRepSeparator + "')"));
    values.push_back(v);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return values;
}

}  // namespace

SweepCsv read_sweep_csv(const std::string& path) {
  CsvReader csv(path);
  SweepCsv out;
  out.path = path;
  std::unique_ptr<SweepKind> kind;
  std::string kinds, old_kind;
  for (const SweepKindInfo& k : sweep_kind_registry()) {
    std::unique_ptr<SweepKind> candidate = k.make();
    const std::vector<std::string> header = sweep_columns(*candidate);
    // One without host and rank holds the same parameters and raw times.
    if (csv.columns() == header || csv.columns() == header_without_rank_columns(header)) {
      out.kind = k.name;
      kind = std::move(candidate);
      break;
    }
    if (csv.columns() == header_without_raw_columns(header)) old_kind = k.name;
    kinds += (kinds.empty() ? "" : ", ") + k.name;
  }
  if (!kind && !old_kind.empty())
    throw InputError(path + ":1: a sweep CSV (kind " + old_kind +
                     ") written before the per-repetition timing columns "
                     "(<timing>_reps_s): it holds no raw times to compare: re-run the sweep "
                     "(into a fresh --out, or after moving the file away)");
  if (!kind)
    throw InputError(path + ":1: not a sweep CSV of this pmlab: its header is no sweep kind's (" +
                     kinds + "; `pmlab sweep --describe` lists their columns)");
  for (const ParamDef& d : kind->params()) out.params.push_back(d.name);
  std::vector<size_t> rep_cols;
  for (const ColumnDef& t : kind->timings()) {
    out.timings.push_back(t.name);
    rep_cols.push_back(csv.column(t.name + "_reps_s"));
  }
  while (csv.next()) {
    SweepCsvRow row;
    row.line = csv.line();
    for (size_t c = 0; c < out.params.size(); ++c) row.params.push_back(csv.text(c));
    for (size_t col : rep_cols) row.repetitions.push_back(repetition_values(csv, col));
    out.rows.push_back(std::move(row));
  }
  return out;
}

void validate_point(const SweepConfig& config, const SweepKind& kind, const Params& point) {
  for_point(config, point, true, [&] { kind.validate(point); });
}

void check_grid_limit(const SweepConfig& config, const Grid& grid, bool force) {
  if (grid.size() > kMaxGridPoints && !force)
    throw UsageError(config.path + ": the grid has " + std::to_string(grid.size()) +
                     " points, more than " + std::to_string(kMaxGridPoints) +
                     ": --force runs (or lists) it anyway");
}

void validate_grid(const SweepConfig& config, const SweepKind& kind, const Grid& grid,
                   const std::function<void(const GridPoint&)>& f) {
  for (uint64_t b = 0; b < grid.builds(); ++b)
    grid.for_each_in_build(b, [&](const GridPoint& p) {
      validate_point(config, kind, p.params);
      if (f) f(p);
    });
}

void parse_shard(const std::string& text, size_t& shard, size_t& shards) {
  const size_t slash = text.find('/');
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  const std::string a = slash == std::string::npos ? "" : text.substr(0, slash);
  const std::string b = slash == std::string::npos ? "" : text.substr(slash + 1);
  if (!digits(a) || !digits(b))
    throw UsageError("--shard: expected i/n with 0 <= i < n (0-based), got '" + text + "'");
  shard = std::stoul(a);
  shards = std::stoul(b);
  if (shards == 0 || shard >= shards)
    throw UsageError("--shard: expected i/n with 0 <= i < n (0-based), got '" + text + "'");
}

struct SweepOutput::State {
  std::string out_dir, name, csv, json;
  std::vector<std::string> header;
  std::optional<FileLock> lock;
  std::set<std::string> done;
  bool exists = false;  // with a complete header line
  std::optional<RowWriter> writer;
};

SweepOutput::SweepOutput(const SweepConfig& config, const SweepKind& kind,
                         const SweepOptions& options)
    : state_(std::make_unique<State>()) {
  State& st = *state_;
  st.out_dir = options.out_dir;
  st.name = config.name;
  st.json = config.json;
  st.header = sweep_columns(kind);
  const size_t param_columns = kind.params().size();
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (!fs::is_directory(options.out_dir))
    throw InputError(options.out_dir + ": cannot create the output directory" +
                     (ec ? " (" + ec.message() + ")" : std::string()));
  const std::string csv = (fs::path(options.out_dir) / (config.name + ".csv")).string();
  st.csv = csv;
  // The CSV is appended and resumed in place, so it must be a regular file
  // (a link to one is followed); other outputs go through AtomicFile's policy.
  const fs::file_status link = fs::symlink_status(csv, ec), target = fs::status(csv, ec);
  if (fs::is_symlink(link) && !fs::exists(target))
    throw UsageError(csv + ": is a dangling symbolic link: not writing through it");
  if (fs::exists(target) && !fs::is_regular_file(target))
    throw UsageError(csv + ": is not a regular file: a sweep appends its rows to one");

  // One writer per CSV, for the whole run, before the file is read or cut.
  try {
    st.lock.emplace(csv + ".lock");
  } catch (const FileLockBusy& e) {
    const std::string holder = e.holder();
    throw InputError(csv + ": another sweep is writing it (" +
                     (holder.empty() ? "its lock file does not say which" : holder) + ", lock " +
                     csv + ".lock): wait for it to end, or use another --out");
  }

  // The file is read and checked (its header, without --resume its rows)
  // before anything in it changes: a refused run leaves it as it was.
  if (fs::exists(csv) && fs::file_size(csv, ec) > 0) {
    const CsvEnd end = csv_end(csv);
    size_t rows = 0;
    std::set<std::string> keys =
        existing_keys(csv, st.header, param_columns, options.resume, end.cut_line, rows);
    const size_t held = rows + (end.cut_line > 1 ? 1 : 0);
    if (!options.resume && held > 0)
      throw UsageError(csv + ": holds " + std::to_string(held) + (held == 1 ? " row" : " rows") +
                       " already" + (end.cut_line > 1 ? " (the last one cut short)" : "") +
                       ": --resume continues the sweep, or remove the file");
    // A row cut by a kill is run again (a header without its newline,
    // ours, is written again): only a line that is not a point is dropped.
    if (end.cut_line > 0) fs::resize_file(csv, end.complete);
    st.exists = end.complete > 0;
    st.done = std::move(keys);
  }
}

SweepOutput::~SweepOutput() = default;

const std::string& SweepOutput::csv() const {
  return state_->csv;
}

bool SweepOutput::done(const Params& point) const {
  return state_->done.count(key_of(point)) > 0;
}

void SweepOutput::mark_done(const Params& point) {
  state_->done.insert(key_of(point));
}

void SweepOutput::write(const std::string& line) {
  State& st = *state_;
  // The outputs appear with the first row: a sweep whose first build fails
  // (valgrind missing, say) leaves no header-only CSV behind.
  if (!st.writer) {
    AtomicFile json((fs::path(st.out_dir) / (st.name + ".json")).string());
    json.stream() << st.json << "\n";
    json.commit();
    st.writer.emplace(st.csv);
    if (!st.exists) st.writer->write(csv_line(st.header));
  }
  st.writer->write(line);
}

bool grid_may_repeat(const SweepConfig& config) {
  for (const Axis& a : config.build)
    if (a.name == "threads") {
      const long long cores = std::max(1u, std::thread::hardware_concurrency());
      bool zero = false, all = false;
      for (const ParamValue& v : a.values) zero |= v.integer == 0, all |= v.integer == cores;
      return zero && all;
    }
  return false;
}

SweepMeasurer::SweepMeasurer(const SweepConfig& config, SweepKind& kind, const Environment& env)
    : config_(config), kind_(kind), env_cells_(env_cells(env)) {}

void SweepMeasurer::start_build(const Params& first) {
  // The first point to run is measured once more before it counts, and that
  // measurement dropped: a process's first 10-20 ms of measured work can run
  // up to 3x slower, whatever that work is, and fall on the first point alone
  // (experiments/RESULTS.md, "The machine").
  build_.reset();
  if (!warmed_ && kind_.needs_warm_up()) {
    Stopwatch warm_watch;
    for_point(config_, first, false, [&] { kind_.build(first)->run(first); });
    kind_s_ += warm_watch.seconds();
  }
  warmed_ = true;
  Stopwatch build_watch;
  build_ = for_point(config_, first, false, [&] { return kind_.build(first); });
  kind_s_ += build_watch.seconds();
  ++builds_;
}

std::string SweepMeasurer::measure(const GridPoint& p) {
  Stopwatch run_watch;
  const Measurement m = for_point(config_, p.params, false, [&] { return build_->run(p.params); });
  kind_s_ += run_watch.seconds();
  std::vector<std::string> cells;
  for (const ParamValue& v : p.params.values()) cells.push_back(v.none ? "" : v.text);
  for (size_t t = 0; t < kind_.timings().size(); ++t) {
    const auto s = t < m.timings.size() ? summarize(m.timings[t]) : std::nullopt;
    for (double v : {s ? s->median : 0, s ? s->min : 0, s ? s->max : 0})
      cells.push_back(s ? number_cell(v) : "");
    std::string reps;
    if (s)
      for (double v : m.timings[t]) reps += (reps.empty() ? "" : kRepSeparator) + number_cell(v);
    cells.push_back(reps);
  }
  for (size_t f = 0; f < kind_.figures().size(); ++f) {
    const bool known = f < m.figures.size() && m.figures[f];
    cells.push_back(known ? number_cell(*m.figures[f]) : "");
  }
  cells.insert(cells.end(), env_cells_.begin(), env_cells_.end());
  return csv_line(cells);
}

SweepSummary run_sweep(const SweepConfig& config, SweepKind& kind, const SweepOptions& options,
                       const Environment& env) {
  Stopwatch total;
  SweepSummary summary;
  const Grid grid(config, options.threads_default);
  check_grid_limit(config, grid, options.force);
  validate_grid(config, kind, grid);
  SweepOutput out(config, kind, options);
  summary.csv = out.csv();
  SweepMeasurer measurer(config, kind, env);
  // A grid whose threads axis holds 0 and this machine's core count holds
  // its points twice: each is run (and written) once.
  const bool may_repeat = grid_may_repeat(config);
  // Whether point p is this run's to measure (in the shard, not in the CSV).
  auto todo = [&](const GridPoint& p) {
    return p.index % options.shards == options.shard && !out.done(p.params);
  };
  for (uint64_t b = 0; b < grid.builds(); ++b) {
    // Counted first, then enumerated again: no list of a build's points is held.
    std::optional<GridPoint> first;
    grid.for_each_in_build(b, [&](GridPoint p) {
      ++summary.points;
      if (p.index % options.shards != options.shard) return;
      ++summary.in_shard;
      if (!todo(p)) {
        ++summary.skipped;
        return;
      }
      if (!first) first = std::move(p);
    });
    if (!first) continue;
    measurer.start_build(first->params);
    for (uint64_t q = first->index - b * grid.per_build(); q < grid.per_build(); ++q) {
      const GridPoint p = grid.point(b, q);
      if (!todo(p)) continue;
      out.write(measurer.measure(p));
      if (may_repeat) out.mark_done(p.params);
      ++summary.run;
      if (options.on_point) options.on_point();
    }
  }
  summary.kind_s = measurer.kind_s();
  summary.builds = measurer.builds();
  summary.total_s = total.seconds();
  return summary;
}

size_t join_sweep_shards(const SweepConfig& config, const SweepKind& kind,
                         const std::vector<std::string>& csvs, const std::string& out_dir,
                         int threads_default) {
  const Grid grid(config, threads_default);
  const std::vector<std::string> header = sweep_columns(kind);
  const size_t param_columns = kind.params().size();
  std::map<std::string, uint64_t> index;  // a point's key: its number
  for (uint64_t b = 0; b < grid.builds(); ++b)
    grid.for_each_in_build(b,
                           [&](const GridPoint& p) { index.emplace(key_of(p.params), p.index); });
  struct Row {
    std::string line, where;
  };
  std::vector<std::optional<Row>> rows(grid.size());
  for (const std::string& path : csvs) {
    CsvReader csv(path);
    if (csv.columns() != header) header_mismatch(path, csv.columns(), header);
    while (csv.next()) {
      std::vector<std::string> cells(header.size());
      for (size_t c = 0; c < header.size(); ++c) cells[c] = csv.text(c);
      const auto it = index.find(
          key_of(std::vector<std::string>(cells.begin(), cells.begin() + param_columns)));
      const std::string where = path + ":" + std::to_string(csv.line());
      if (it == index.end())
        throw InputError(where + ": a row of no point of " + config.path +
                         " (another config, its [quick] values, or another thread count: "
                         "`threads` is a parameter, so give --threads as the shards ran)");
      std::optional<Row>& row = rows[size_t(it->second)];
      if (row)
        throw InputError(where + ": point " + std::to_string(it->second) + " again (also " +
                         row->where + "): the shards overlap");
      row = Row{csv_line(cells), where};
    }
  }
  std::vector<uint64_t> missing;
  for (uint64_t i = 0; i < rows.size(); ++i)
    if (!rows[size_t(i)]) missing.push_back(i);
  if (!missing.empty()) {
    std::string first;
    for (size_t i = 0; i < std::min<size_t>(missing.size(), 10); ++i)
      first += (i ? ", " : "") + std::to_string(missing[i]);
    throw InputError(std::to_string(missing.size()) + " of " + std::to_string(rows.size()) +
                     " points of " + config.path + " are in no file given (" + first +
                     (missing.size() > 10 ? ", ..." : "") +
                     "): run their shards (--resume completes one), or add their CSVs");
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const std::string out = (fs::path(out_dir) / (config.name + ".csv")).string();
  if (fs::exists(out))
    throw UsageError(out + ": exists: the joined CSV is written new (remove it, or another --out)");
  AtomicFile file(out);
  file.stream() << csv_line(header);
  for (const std::optional<Row>& row : rows) file.stream() << row->line;
  file.commit();
  return rows.size();
}

}  // namespace pmlab
