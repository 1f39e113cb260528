#include "study/cpu_caches.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <sstream>

#include <hwloc.h>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define PMLAB_HAVE_CPUID 1
#endif

#include "base/error.h"
#include "base/trim.h"

namespace pmlab {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower((unsigned char)c));
  return s;
}

// "48K" -> 49152: digits, then (with_units) an optional B, K, M or G (KB,
// KiB, ...: binary); 0 when it does not parse.
size_t parse_count(const std::string& text, bool with_units) {
  const std::string t = trim(text);
  size_t digits = 0;
  while (digits < t.size() && std::isdigit((unsigned char)t[digits])) ++digits;
  if (digits == 0 || digits > 12) return 0;  // 12 digits: far beyond any cache
  const unsigned long long v = std::stoull(t.substr(0, digits));
  const std::string unit = lower(trim(t.substr(digits)));
  if (unit.empty()) return size_t(v);
  if (!with_units) return 0;
  int shift = -1;
  if (unit == "b") shift = 0;
  if (unit == "k" || unit == "kb" || unit == "kib") shift = 10;
  if (unit == "m" || unit == "mb" || unit == "mib") shift = 20;
  if (unit == "g" || unit == "gb" || unit == "gib") shift = 30;
  if (shift < 0 || v > (SIZE_MAX >> shift)) return 0;  // unknown unit, or it would wrap
  return size_t(v) << shift;
}

int type_rank(CacheType t) {
  return t == CacheType::Data ? 0 : t == CacheType::Instruction ? 1 : 2;
}

void sort_levels(std::vector<CacheLevel>& levels) {
  std::stable_sort(levels.begin(), levels.end(), [](const CacheLevel& a, const CacheLevel& b) {
    return a.level != b.level ? a.level < b.level : type_rank(a.type) < type_rank(b.type);
  });
}

bool has_size(const CacheReport& r) {
  return std::any_of(r.levels.begin(), r.levels.end(),
                     [](const CacheLevel& c) { return c.size_bytes > 0; });
}

// Leaf 4 or 0x8000001D (the same layout) describes a cache: a data,
// instruction or unified one before the first subleaf of type 0.
bool deterministic_leaf_answers(const CpuidFn& cpuid, unsigned leaf) {
  for (unsigned i = 0; i < 32; ++i) {
    const unsigned type = cpuid(leaf, i).eax & 0x1f;
    if (type == 0) return false;
    if (type <= 3) return true;  // 4-31 are reserved
  }
  return false;
}

using Topology = std::unique_ptr<hwloc_topology, void (*)(hwloc_topology_t)>;

CacheType cache_type(hwloc_obj_cache_type_t t) {
  return t == HWLOC_OBJ_CACHE_DATA          ? CacheType::Data
         : t == HWLOC_OBJ_CACHE_INSTRUCTION ? CacheType::Instruction
                                            : CacheType::Unified;
}

// The cores in obj's cpuset: PUs when the topology has no cores.
size_t cores_of(hwloc_topology_t topo, hwloc_obj_t obj) {
  const int cores = hwloc_get_nbobjs_inside_cpuset_by_type(topo, obj->cpuset, HWLOC_OBJ_CORE);
  if (cores > 0) return size_t(cores);
  const int pus = hwloc_get_nbobjs_inside_cpuset_by_type(topo, obj->cpuset, HWLOC_OBJ_PU);
  return pus > 0 ? size_t(pus) : 0;
}

// Adds an unknown L1d, L2, L3 where the source had none.
void complete(CacheReport& r) {
  for (int level = 1; level <= 3; ++level) {
    if (data_cache(r.levels, level)) continue;
    CacheLevel c;
    c.level = level;
    c.type = level == 1 ? CacheType::Data : CacheType::Unified;
    c.source = "unknown";
    c.note = r.source == "unknown"
                 ? "hwloc reports no caches: neither sysfs nor CPUID describes them"
                 : "not reported by " + r.source;
    r.levels.push_back(c);
  }
  sort_levels(r.levels);
}

[[noreturn]] void bad_item(const std::string& item, const std::string& why) {
  throw UsageError("PMLAB_CACHES: cannot read '" + item + "': " + why +
                   " (expected e.g. L1d=48K,L2=1M/64/16,L3=32M: keys L1d, L1i, L2, L3; "
                   "SIZE[/LINE[/WAYS]], sizes in bytes or with K, M, G)");
}

// The override key's level and type; false for unknown keys.
bool override_key(const std::string& key, CacheLevel& c) {
  const std::string k = lower(key);
  if (k == "l1d" || k == "l1")
    c.level = 1, c.type = CacheType::Data;
  else if (k == "l1i")
    c.level = 1, c.type = CacheType::Instruction;
  else if (k == "l2")
    c.level = 2, c.type = CacheType::Unified;
  else if (k == "l3")
    c.level = 3, c.type = CacheType::Unified;
  else
    return false;
  return true;
}

// An override of L2 or L3 replaces that level's data or unified cache.
bool same_cache(const CacheLevel& a, const CacheLevel& b) {
  if (a.level != b.level) return false;
  const bool ai = a.type == CacheType::Instruction, bi = b.type == CacheType::Instruction;
  return ai == bi;
}

}  // namespace

const char* to_string(CacheType t) {
  return t == CacheType::Data ? "Data" : t == CacheType::Instruction ? "Instruction" : "Unified";
}

std::string cache_name(const CacheLevel& c) {
  return "L" + std::to_string(c.level) +
         (c.type == CacheType::Data          ? "d"
          : c.type == CacheType::Instruction ? "i"
                                             : "");
}

CacheReport read_hwloc_caches(const std::string& xml, HwlocComponents components) {
  hwloc_topology_t raw = nullptr;
  if (hwloc_topology_init(&raw) != 0) throw InputError("hwloc: cannot initialise a topology");
  const Topology topo(raw, hwloc_topology_destroy);
  // Every cache, instruction ones too (hwloc leaves those out by default),
  // and every PU, those this process may not run on too: the caches are the
  // machine's, whatever the process's binding.
  hwloc_topology_set_cache_types_filter(raw, HWLOC_TYPE_FILTER_KEEP_ALL);
  hwloc_topology_set_icache_types_filter(raw, HWLOC_TYPE_FILTER_KEEP_ALL);
  hwloc_topology_set_flags(raw, HWLOC_TOPOLOGY_FLAG_INCLUDE_DISALLOWED);
  if (!xml.empty()) {
    if (hwloc_topology_set_xml(raw, xml.c_str()) != 0)
      throw InputError(xml + ": hwloc cannot read it as a topology");
  } else if (components == HwlocComponents::NoCpuid) {
    const unsigned long blacklist = HWLOC_TOPOLOGY_COMPONENTS_FLAG_BLACKLIST;
    if (hwloc_topology_set_components(raw, blacklist, "x86") != 0)
      throw InputError("hwloc: cannot leave out its x86 component");
  }
  CacheReport r;
  r.source = "hwloc";
  if (hwloc_topology_load(raw) != 0) {
    if (xml.empty()) return r;  // this machine: no caches known, which detect_caches says
    throw InputError(xml + ": hwloc cannot load it as a topology");
  }
  const hwloc_obj_t pu = hwloc_get_obj_by_type(raw, HWLOC_OBJ_PU, 0);
  for (hwloc_obj_t o = pu ? pu->parent : nullptr; o; o = o->parent) {
    if (!hwloc_obj_type_is_cache(o->type)) continue;
    const auto& a = o->attr->cache;
    CacheLevel c;
    c.level = int(a.depth);
    c.type = cache_type(a.type);
    c.size_bytes = size_t(a.size);
    c.line_bytes = a.linesize;
    // hwloc: -1 fully associative (one set: size / line ways, as the CPUID
    // leaves count it), 0 unknown.
    c.ways = a.associativity > 0   ? size_t(a.associativity)
             : a.associativity < 0 ? (c.line_bytes ? c.size_bytes / c.line_bytes : 0)
                                   : 0;
    c.cores = cores_of(raw, o);
    c.source = "hwloc";
    if (c.level > 0) r.levels.push_back(c);
  }
  sort_levels(r.levels);
  return r;
}

CpuidFn native_cpuid() {
#ifdef PMLAB_HAVE_CPUID
  return [](unsigned leaf, unsigned subleaf) {
    CpuidRegs r;
    __cpuid_count(leaf, subleaf, r.eax, r.ebx, r.ecx, r.edx);
    return r;
  };
#else
  return {};
#endif
}

CpuidCacheLeaves cpuid_cache_leaves(const CpuidFn& cpuid) {
  CpuidCacheLeaves r;
  if (!cpuid) return r;
  const unsigned max_basic = cpuid(0, 0).eax, max_ext = cpuid(0x80000000u, 0).eax;
  if (max_basic >= 4 && deterministic_leaf_answers(cpuid, 4)) {
    r.source = "cpuid 4";
  } else if (max_ext >= 0x8000001Du && deterministic_leaf_answers(cpuid, 0x8000001Du)) {
    r.source = "cpuid 0x8000001d";
  } else if (max_ext >= 0x80000006u) {
    // 0x80000005: ECX L1d, EDX L1i, size KB in 31-24; 0x80000006: ECX L2,
    // size KB in 31-16; EDX L3 in 512 KiB units in 31-18.
    const CpuidRegs l1 = cpuid(0x80000005u, 0), l23 = cpuid(0x80000006u, 0);
    r.legacy_l3_bytes = size_t(l23.edx >> 18) * (size_t(512) << 10);
    if ((l1.ecx >> 24) || (l1.edx >> 24) || (l23.ecx >> 16) || r.legacy_l3_bytes)
      r.source = "cpuid 0x80000005/6";
  }
  return r;
}

std::vector<CacheLevel> parse_cache_overrides(const std::string& text) {
  std::vector<CacheLevel> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');) {
    item = trim(item);
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    CacheLevel c;
    if (eq == std::string::npos) bad_item(item, "no '='");
    if (!override_key(trim(item.substr(0, eq)), c)) bad_item(item, "unknown key");
    const std::string value = item.substr(eq + 1);
    if (trim(value).empty() || value.back() == '/') bad_item(item, "expected SIZE[/LINE[/WAYS]]");
    std::vector<std::string> parts;
    std::stringstream v(value);
    for (std::string part; std::getline(v, part, '/');) parts.push_back(part);
    if (parts.empty() || parts.size() > 3) bad_item(item, "expected SIZE[/LINE[/WAYS]]");
    c.size_bytes = parse_count(parts[0], true);
    if (c.size_bytes == 0) bad_item(item, "the size does not parse or is 0");
    if (parts.size() > 1 && (c.line_bytes = parse_count(parts[1], false)) == 0)
      bad_item(item, "the line is not a positive number of bytes");
    if (parts.size() > 2 && (c.ways = parse_count(parts[2], false)) == 0)
      bad_item(item, "the ways are not a positive number");
    for (const CacheLevel& o : out)
      if (same_cache(o, c)) bad_item(item, cache_name(c) + " given twice");
    c.source = "env";
    out.push_back(c);
  }
  return out;
}

void apply_cache_overrides(CacheReport& report, const std::vector<CacheLevel>& overrides) {
  if (overrides.empty()) return;
  for (const CacheLevel& o : overrides) {
    auto it = std::find_if(report.levels.begin(), report.levels.end(),
                           [&](const CacheLevel& c) { return same_cache(c, o); });
    if (it == report.levels.end()) {
      report.levels.push_back(o);
    } else {
      const CacheType type = it->type;  // a split L2's "Data" stays
      *it = o;
      it->type = type;
    }
  }
  sort_levels(report.levels);
  bool all = true;
  for (int level = 1; level <= 3; ++level) {
    const CacheLevel* c = data_cache(report.levels, level);
    all = all && c && c->source == "env";
  }
  report.source = all ? "PMLAB_CACHES" : "PMLAB_CACHES, then " + report.source;
}

CacheSources machine_cache_sources() {
  CacheSources s;
  s.cpuid = native_cpuid();
  if (const char* env = std::getenv("PMLAB_CACHES")) s.overrides = env;
  return s;
}

CacheReport detect_caches(const CacheSources& sources) {
  CacheReport r = read_hwloc_caches(sources.hwloc_os_xml, HwlocComponents::NoCpuid);
  std::string label = "sysfs";
  if (has_size(r)) {
    r.source = label;
  } else {
    r = read_hwloc_caches(sources.hwloc_xml, HwlocComponents::All);
    label = "cpuid";
    const CpuidCacheLeaves leaves = cpuid_cache_leaves(sources.cpuid);
    r.source = leaves.source.empty() ? label : leaves.source;
    // The legacy leaves' L3 is the package's; hwloc gives it to every core.
    auto l3 = std::find_if(r.levels.begin(), r.levels.end(), [](const CacheLevel& c) {
      return c.level == 3 && c.type != CacheType::Instruction;
    });
    if (leaves.legacy_l3_bytes && l3 != r.levels.end() &&
        l3->size_bytes == leaves.legacy_l3_bytes) {
      const std::string figure = format_bytes(leaves.legacy_l3_bytes);
      CacheLevel c;
      c.level = 3;
      c.source = "unknown";
      c.note = "CPUID 0x80000006 gives " + figure +
               ": the whole package's L3, on a virtual machine an aggregate, not one core's "
               "share; PMLAB_CACHES=L3=SIZE gives it";
      *l3 = c;
      r.source += " (its L3 of " + figure + " is the package's: unknown)";
    }
  }
  for (CacheLevel& c : r.levels)
    if (c.source == "hwloc") c.source = label;
  if (r.levels.empty()) r.source = "unknown";
  complete(r);
  if (!sources.overrides.empty())
    apply_cache_overrides(r, parse_cache_overrides(sources.overrides));
  return r;
}

CacheReport detect_caches() {
  return detect_caches(machine_cache_sources());
}

const CacheLevel* data_cache(const std::vector<CacheLevel>& caches, int level) {
  for (const CacheLevel& c : caches)
    if (c.level == level && c.type != CacheType::Instruction) return &c;
  return nullptr;
}

size_t data_cache_bytes(const std::vector<CacheLevel>& caches, int level) {
  const CacheLevel* c = data_cache(caches, level);
  return c ? c->size_bytes : 0;
}

std::string describe_caches(const std::vector<CacheLevel>& caches) {
  std::string s;
  for (const CacheLevel& c : caches) {
    s += (s.empty() ? "" : ";") + cache_name(c) + ":";
    if (c.size_bytes == 0) {
      s += "unknown";
      continue;
    }
    s += format_bytes(c.size_bytes);
    if (c.line_bytes) s += "/" + std::to_string(c.line_bytes) + "B";
    if (c.ways) s += "/" + std::to_string(c.ways) + "w";
    s += "/" + c.source;
  }
  return s;
}

std::string format_bytes(size_t bytes) {
  if (bytes == 0) return "0";
  const char* units[] = {"", "K", "M", "G"};
  int u = 0;
  while (u < 3 && bytes % 1024 == 0) bytes /= 1024, ++u;
  return std::to_string(bytes) + units[u];
}

}  // namespace pmlab
