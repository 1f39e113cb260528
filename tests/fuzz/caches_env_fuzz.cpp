// PMLAB_CACHES: the override text parsed, applied over a recorded report and
// described as the sweep's caches cell. An override that parses must give a
// positive size and source "env" for each level it names, once each.
#include <cstring>

#include "fuzz_support.h"
#include "study/cpu_caches.h"

using namespace pmlab;

namespace {

CacheReport recorded() {
  CacheReport r;
  r.source = "sysfs";
  CacheLevel l1;
  l1.level = 1, l1.type = CacheType::Data, l1.size_bytes = 48 << 10, l1.line_bytes = 64;
  l1.ways = 12, l1.source = "sysfs";
  CacheLevel l2 = l1;
  l2.level = 2, l2.type = CacheType::Unified, l2.size_bytes = 1 << 20, l2.ways = 8;
  CacheLevel l3;
  l3.level = 3, l3.source = "unknown", l3.note = "none";
  r.levels = {l1, l2, l3};
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* p = reinterpret_cast<const char*>(data);
  const std::string text(p, strnlen(p, size));  // an environment variable ends at NUL
  fuzz::refused_or_ran([&] {
    const std::vector<CacheLevel> overrides = parse_cache_overrides(text);
    for (size_t i = 0; i < overrides.size(); ++i) {
      const CacheLevel& c = overrides[i];
      if (c.size_bytes == 0 || c.source != "env" || c.level < 1 || c.level > 3)
        fuzz::fail("an override without a size, source env or a level 1-3");
      for (size_t j = 0; j < i; ++j)
        if (cache_name(overrides[j]) == cache_name(c)) fuzz::fail("a level overridden twice");
      format_bytes(c.size_bytes);
    }
    CacheReport report = recorded();
    apply_cache_overrides(report, overrides);
    for (const CacheLevel& o : overrides) {
      bool found = false;
      for (const CacheLevel& c : report.levels)
        found = found || (cache_name(c) == cache_name(o) && c.size_bytes == o.size_bytes);
      if (!found) fuzz::fail("an override is missing from the report");
    }
    describe_caches(report.levels);
  });
  return 0;
}
