// Simulated caches: running a program under valgrind's cachegrind with a
// chosen cache hierarchy and reading back its event counts.
//
// Cachegrind (valgrind 3.19) simulates a first-level instruction cache (I1),
// a first-level data cache (D1) and a unified last-level cache (LL) of the
// sizes given by --I1/--D1/--LL=size,ways,line. It refuses a geometry unless
// the line is a power of two of at least 16 bytes, the size exceeds the line,
// and size / (ways * line) -- the number of sets -- is a whole power of two
// (ways = 0 crashes it); check_cache_geometry applies the same rules first,
// so a bad config fails before anything runs. Sizes need not be powers of
// two: 48K with 12 ways and 64-byte lines is 64 sets.
//
// The output file (--cachegrind-out-file) holds "desc:" lines (the caches
// simulated), "cmd:", "events: Ir I1mr ILmr Dr D1mr DLmr Dw D1mw DLmw", the
// per-line counts, and "summary:" with the totals in the events' order:
// instructions executed (Ir), data reads (Dr) and writes (Dw), and their
// misses in I1/D1 (I1mr, D1mr, D1mw) and in LL (ILmr, DLmr, DLmw).
// Cachegrind counts the whole process, start-up and exit included; 3.19 has
// no client requests to measure only a region, so callers subtract a second
// run that does everything but the region (see experiments/cache_kernel.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <map>
#include <string>
#include <vector>

namespace pmlab {

struct CacheGeometry {
  size_t size_bytes = 0, ways = 0, line_bytes = 0;
};

// UsageError starting with `name` (how the caller's user spelt the cache, e.g.
// "llc=196608, llc_ways=16, line=64") when cachegrind would refuse the
// geometry; the message gives the computed set count where that is the cause.
void check_cache_geometry(const CacheGeometry& g, const std::string& name);

// "size,ways,line": the value of --I1, --D1 and --LL.
std::string cachegrind_option_value(const CacheGeometry& g);

struct CacheHierarchy {
  CacheGeometry i1{32768, 8, 64}, d1{49152, 12, 64}, ll{1048576, 16, 64};
};

// The valgrind to run: PMLAB_VALGRIND when set (InputError when it is not an
// executable file), else the first executable `valgrind` on PATH. InputError
// "valgrind not found: install it with `sudo apt-get install valgrind`" when
// there is none.
std::string find_valgrind();

// Event name -> total count, from the "events:" and "summary:" lines.
using CachegrindCounts = std::map<std::string, uint64_t>;

struct CachegrindOutput {
  std::vector<std::string>
      desc;  // the "desc:" lines' text, e.g. "LL cache: 262144 B, 64 B, 16-way associative"
  CachegrindCounts counts;
};

// InputError "path:line: what" for a file without events: or summary:, a
// summary whose count differs from the events', or a count that is not a
// non-negative integer.
CachegrindOutput parse_cachegrind_output(std::istream& in, const std::string& path);
CachegrindOutput read_cachegrind_output(const std::string& path);

// A counted event of a parse (InputError naming the event when it is absent).
uint64_t cachegrind_count(const CachegrindCounts& counts, const std::string& event);

struct CachegrindRun {
  std::string valgrind;  // "" : find_valgrind()
  CacheHierarchy caches;
  std::vector<std::string> command;  // the program and its arguments
};

struct CachegrindResult {
  CachegrindCounts counts;
  std::string program_stdout;  // what the program printed (valgrind's own text goes to stderr)
  double seconds = 0;          // wall clock of the valgrind run
};

// Runs `valgrind --tool=cachegrind --cache-sim=yes --I1=.. --D1=.. --LL=..
// --cachegrind-out-file=TMP command...` with TMP (and the program's captured
// output) in a private temporary directory removed afterwards. Checks the
// geometries first (UsageError), then that the simulated caches are those
// asked for. InputError when valgrind is missing, when the program or
// valgrind fails (with the tail of their messages) or the output is unreadable.
// Safe to call from several threads at once.
CachegrindResult run_cachegrind(const CachegrindRun& run);

}  // namespace pmlab
