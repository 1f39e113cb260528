#include "study/cpu_caches.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define PMLAB_HAVE_CPUID 1
#endif

#include "base/error.h"

namespace pmlab {

namespace {

namespace fs = std::filesystem;

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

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

std::string read_line(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  return trim(s);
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

// Leaf 4 or 0x8000001D: one subleaf per cache until type 0.
std::vector<CacheLevel> deterministic_leaf(const CpuidFn& cpuid, unsigned leaf) {
  std::vector<CacheLevel> levels;
  for (unsigned i = 0; i < 32; ++i) {
    const CpuidRegs r = cpuid(leaf, i);
    const unsigned type = r.eax & 0x1f;
    if (type == 0) break;
    if (type > 3) continue;  // reserved
    CacheLevel c;
    c.level = int((r.eax >> 5) & 7);
    c.type = type == 1 ? CacheType::Data : type == 2 ? CacheType::Instruction : CacheType::Unified;
    c.ways = (r.ebx >> 22) + 1;
    const size_t partitions = ((r.ebx >> 12) & 0x3ff) + 1;
    c.line_bytes = (r.ebx & 0xfff) + 1;
    const size_t sets = size_t(r.ecx) + 1;
    c.size_bytes = c.ways * partitions * c.line_bytes * sets;
    c.source = "cpuid";
    levels.push_back(c);
  }
  return levels;
}

// The 4-bit associativity code of 0x80000006 (AMD's encoding) -> ways; 0
// for codes that give no count (disabled, reserved, "see 0x8000001D").
size_t legacy_l2_ways(unsigned code, size_t size, size_t line) {
  switch (code) {
    case 0x1:
      return 1;
    case 0x2:
      return 2;
    case 0x4:
      return 4;
    case 0x6:
      return 8;
    case 0x8:
      return 16;
    case 0xA:
      return 32;
    case 0xB:
      return 48;
    case 0xC:
      return 64;
    case 0xD:
      return 96;
    case 0xE:
      return 128;
    case 0xF:
      return line ? size / line : 0;  // fully associative: one set
    default:
      return 0;
  }
}

// 0x80000005's L1 register: size KB 31-24, ways 23-16 (0xFF fully), line 7-0.
CacheLevel legacy_l1(uint32_t reg, CacheType type) {
  CacheLevel c;
  c.level = 1;
  c.type = type;
  c.size_bytes = size_t(reg >> 24) << 10;
  c.line_bytes = reg & 0xff;
  const unsigned assoc = (reg >> 16) & 0xff;
  c.ways = assoc == 0xff ? (c.line_bytes ? c.size_bytes / c.line_bytes : 0) : assoc;
  c.source = "cpuid";
  return c;
}

CacheReport legacy_leaves(const CpuidFn& cpuid) {
  CacheReport r;
  r.source = "cpuid 0x80000005/6";
  const CpuidRegs l1 = cpuid(0x80000005u, 0), l23 = cpuid(0x80000006u, 0);
  for (const CacheLevel& c :
       {legacy_l1(l1.ecx, CacheType::Data), legacy_l1(l1.edx, CacheType::Instruction)})
    if (c.size_bytes) r.levels.push_back(c);
  CacheLevel l2;
  l2.level = 2;
  l2.size_bytes = size_t(l23.ecx >> 16) << 10;
  l2.line_bytes = l23.ecx & 0xff;
  l2.ways = legacy_l2_ways((l23.ecx >> 12) & 0xf, l2.size_bytes, l2.line_bytes);
  l2.source = "cpuid";
  if (l2.size_bytes) r.levels.push_back(l2);
  // EDX 31-18 in 512 KiB units: the package's L3, not one core's share.
  const size_t l3 = size_t(l23.edx >> 18) * (size_t(512) << 10);
  if (l3) {
    CacheLevel c;
    c.level = 3;
    c.source = "unknown";
    c.note = "CPUID 0x80000006 gives " + format_bytes(l3) +
             ": the whole package's L3, on a virtual machine an aggregate, not one core's "
             "share; PMLAB_CACHES=L3=SIZE gives it";
    r.levels.push_back(c);
    r.source += " (its L3 of " + format_bytes(l3) + " is the package's: unknown)";
  }
  return r;
}

// Adds an unknown L1d, L2, L3 where the source had none.
void complete(CacheReport& r) {
  for (int level = 1; level <= 3; ++level) {
    if (data_cache(r.levels, level)) continue;
    CacheLevel c;
    c.level = level;
    c.type = level == 1 ? CacheType::Data : CacheType::Unified;
    c.source = "unknown";
    c.note = r.source == "unknown" ? "no sysfs cache directory and no CPUID leaf describes it"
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

CacheReport read_sysfs_caches(const std::string& root) {
  CacheReport r;
  r.source = "sysfs";
  std::error_code ec;
  const fs::path dir = fs::path(root) / "cpu0" / "cache";
  if (!fs::is_directory(dir, ec)) return r;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().filename().string().rfind("index", 0) != 0) continue;
    const fs::path p = entry.path();
    const std::string type = read_line(p / "type");
    CacheLevel c;
    if (type == "Data")
      c.type = CacheType::Data;
    else if (type == "Instruction")
      c.type = CacheType::Instruction;
    else if (type == "Unified")
      c.type = CacheType::Unified;
    else
      continue;  // "Unknown" or missing: nothing to report
    c.level = int(parse_count(read_line(p / "level"), false));
    if (c.level == 0) continue;
    c.size_bytes = parse_count(read_line(p / "size"), true);
    c.line_bytes = parse_count(read_line(p / "coherency_line_size"), false);
    c.ways = parse_count(read_line(p / "ways_of_associativity"), false);
    c.source = "sysfs";
    r.levels.push_back(c);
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

CacheReport decode_cpuid_caches(const CpuidFn& cpuid) {
  CacheReport r;
  if (!cpuid) return r;
  const unsigned max_basic = cpuid(0, 0).eax, max_ext = cpuid(0x80000000u, 0).eax;
  if (max_basic >= 4) {
    r.levels = deterministic_leaf(cpuid, 4);
    r.source = "cpuid 4";
    if (has_size(r)) return r;
  }
  if (max_ext >= 0x8000001Du) {
    r.levels = deterministic_leaf(cpuid, 0x8000001Du);
    r.source = "cpuid 0x8000001d";
    if (has_size(r)) return r;
  }
  if (max_ext >= 0x80000006u) {
    r = legacy_leaves(cpuid);
    if (!r.levels.empty()) return r;
  }
  return {};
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

CacheReport detect_caches() {
  CacheReport r = read_sysfs_caches("/sys/devices/system/cpu");
  if (!has_size(r)) r = decode_cpuid_caches(native_cpuid());
  if (r.levels.empty()) r.source = "unknown";
  complete(r);
  if (const char* env = std::getenv("PMLAB_CACHES"); env && *env)
    apply_cache_overrides(r, parse_cache_overrides(env));
  return r;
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
