// pmlab info: the machine and build that measurements here would record
// (the environment columns of sweep rows), the caches level by level.
#include <iomanip>
#include <iostream>

#include <tbb/info.h>

#include "cli/cli_common.h"
#include "study/environment.h"
#include "base/stopwatch.h"

namespace pmlab::cli {

namespace {

// Unknown numbers are null, not 0.
Json known(size_t v) {
  return v ? Json(v) : Json(nullptr);
}

Json to_json(const CacheLevel& c) {
  return {{"name", cache_name(c)},
          {"level", c.level},
          {"type", to_string(c.type)},
          {"size_bytes", known(c.size_bytes)},
          {"line_bytes", known(c.line_bytes)},
          {"ways", known(c.ways)},
          {"source", c.source},
          {"note", c.note.empty() ? Json(nullptr) : Json(c.note)}};
}

std::string cell(size_t v, const char* unit) {
  return v ? std::to_string(v) + unit : "-";
}

void run(const OutputArgs& out) {
  Stopwatch total;
  ThreadLimit limit(out.threads);
  const Environment env = environment();

  Json caches = Json::array();
  for (const CacheLevel& c : env.caches) caches.push_back(to_json(c));
  Json j = {
      {"command", "info"},
      {"threads", limit.threads()},
      {"cpu_model", env.cpu_model},
      {"cores", tbb::info::default_concurrency()},
      {"caches", caches},
      {"cache_source", env.cache_source},
      {"compiler", env.compiler},
      {"flags", env.flags},
      {"build_type", env.build_type},
      {"git_revision", env.git_revision},
      {"date", env.date},
  };
  j["time_s"] = {{"total", total.seconds()}};
  if (out.json) return print_json(j);

  std::ostream& os = std::cout;
  for (const char* key : {"cpu_model", "cores", "threads", "cache_source", "compiler", "flags",
                          "build_type", "git_revision"}) {
    const Json& v = j[key];
    os << std::left << std::setw(14) << key << (v.is_string() ? v.get<std::string>() : v.dump())
       << "\n";
  }
  os << "\n"
     << std::left << std::setw(6) << "cache" << std::setw(13) << "type" << std::setw(8) << "size"
     << std::setw(6) << "line" << std::setw(6) << "ways"
     << "source\n";
  for (const CacheLevel& c : env.caches) {
    os << std::setw(6) << cache_name(c) << std::setw(13) << to_string(c.type) << std::setw(8)
       << (c.size_bytes ? format_bytes(c.size_bytes) : "-") << std::setw(6)
       << cell(c.line_bytes, "B") << std::setw(6) << cell(c.ways, "") << c.source;
    if (!c.note.empty()) os << ": " << c.note;
    os << "\n";
  }
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto out = std::make_shared<OutputArgs>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Describe this machine and build as sweep rows record them: CPU, cores, caches");
  cmd->footer(
      "Caches: level, type, size, line, ways and source (sysfs, cpuid, env = PMLAB_CACHES, or "
      "unknown, with a note saying why). PMLAB_CACHES=L1d=48K,L2=1M/64/8,L3=32M overrides "
      "levels (KEY=SIZE[/LINE[/WAYS]]). With --json, unknown numbers (and no note) are null; "
      "keys: command, threads, cpu_model, cores, caches, cache_source, compiler, flags, "
      "build_type, git_revision, date, time_s.");
  add_output_args(*cmd, *out);
  cmd->callback([out] { run(*out); });
}

}  // namespace pmlab::cli
