// Spec strings and the other one-line values a user types: index specs
// (built and queried on a few points, exact back ends against brute force),
// built-in scene specs, random:N point sources, --emitter, --shard, --map,
// regions, and every sweep parameter's value syntax. The input is one
// argument: it ends at its first NUL, as argv does.
#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "accuracy/sample_set.h"
#include "base/points_csv.h"
#include "base/spec.h"
#include "fuzz_support.h"
#include "indexes/registry.h"
#include "photon/photon_tracer.h"
#include "scene/builtin_scenes.h"
#include "study/sweep.h"
#include "study/sweep_config.h"

using namespace pmlab;

namespace {

// Parameters that only make work (FLANN's trees, a terrain's cells, random
// points) are skipped above these: the fuzzer looks for wrong parsing.
bool too_slow(const Spec& spec) {
  for (const auto& [k, v] : spec.params) {
    const double d = std::strtod(v.c_str(), nullptr);
    if ((k == "trees" && d > 16) || (k == "n" && d > 64)) return true;
  }
  return false;
}

std::vector<float> sorted_dist2(const std::vector<Neighbor>& found) {
  std::vector<float> d;
  for (const Neighbor& n : found) d.push_back(n.dist2);
  std::sort(d.begin(), d.end());
  return d;
}

void try_index(const std::string& text, const Spec& spec) {
  static const std::vector<Vec3f> points = random_points(64, 7);
  fuzz::refused_or_ran([&] {
    std::unique_ptr<PointIndex> index = make_index(text);
    if (too_slow(spec)) return;
    index->build(points.data(), points.size());
    set_query_params(*index, text);
    std::unique_ptr<PointIndex> brute = make_index("brute");
    brute->build(points.data(), points.size());
    QueryStats stats;
    std::vector<Neighbor> got, want;
    const Vec3f q(0.5f, 0.5f, 0.5f);
    index->knn(q, 5, INFINITY, got, stats);
    brute->knn(q, 5, INFINITY, want, stats);
    for (const Neighbor& n : got)
      if (n.id >= points.size()) fuzz::fail(text + ": a neighbour id out of range");
    if (index->exact() && sorted_dist2(got) != sorted_dist2(want))
      fuzz::fail(text + ": an exact back end disagrees with brute force");
  });
}

// One parameter of each kind of value (type, whether "none" is one): the
// parser depends on nothing else, and each refusal costs a thrown exception.
void try_params(const std::string& text) {
  static const std::vector<ParamDef> defs = [] {
    std::vector<ParamDef> d;
    for (const std::string& kind : sweep_kinds())
      for (const ParamDef& def : sweep_kind_info(kind).make()->params())
        if (std::none_of(d.begin(), d.end(), [&](const ParamDef& o) {
              return o.type == def.type && o.takes_none == def.takes_none;
            }))
          d.push_back(def);
    return d;
  }();
  for (const ParamDef& def : defs) fuzz::refused_or_ran([&] { parse_param_value(def, text); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* p = reinterpret_cast<const char*>(data);
  const std::string text(p, strnlen(p, size));

  Spec spec;
  if (fuzz::refused_or_ran([&] { spec = parse_spec(text); })) {
    if (spec.name.empty()) fuzz::fail("parse_spec accepted an empty name");
    SpecReader reader(spec);
    for (const auto& param : spec.params) {
      const std::string& k = param.first;
      fuzz::refused_or_ran([&] { reader.number(k, 0); });
      fuzz::refused_or_ran([&] { reader.integer(k, 0); });
      if (reader.string(k, "") != param.second) fuzz::fail("SpecReader::string changed a value");
    }
    fuzz::refused_or_ran([&] { reader.finish(); });
    try_index(text, spec);
    if (!too_slow(spec) && is_builtin(text))
      fuzz::refused_or_ran([&] { fuzz::check_soup(make_builtin(text).soup); });
  }
  if (text.rfind("random:", 0) == 0 && std::strtod(text.c_str() + 7, nullptr) <= 1e4)
    fuzz::refused_or_ran([&] {
      if (const auto r = parse_random_source(text))
        for (const Vec3f& v : random_points(r->n, r->seed.value_or(1)))
          if (!isfinite(v)) fuzz::fail("a random point is not finite");
    });
  fuzz::refused_or_ran([&] { parse_emitter(text); });
  fuzz::refused_or_ran([&] {
    size_t shard = 0, shards = 0;
    parse_shard(text, shard, shards);
    if (shards == 0 || shard >= shards) fuzz::fail("parse_shard accepted " + text);
  });
  fuzz::refused_or_ran([&] { parse_map_kind(text); });
  parse_region(text);
  try_params(text);
  return 0;
}
