// The exact k nearest neighbours of a data set's queries (the ground truth
// that approximate back ends' recall is scored against), computed once and
// cached on disk (docs/formats.md, "Ground-truth cache files"): one file per
// key in $XDG_CACHE_HOME/pmlab/ground-truth (else
// $HOME/.cache/pmlab/ground-truth), like the reference cache
// (accuracy/reference_cache.h).
//
// The truth of a query is the points of its map within the radius cap,
// sorted by (dist2, id), the first min(k, map size) of them: ties at the
// k-th distance go to the lower ids, so the truth for k is a prefix of the
// truth for any larger k. dist2 is computed as the brute back end computes
// it (length_squared(p - q) in float).
//
// The key hashes (FNV-1a 64) everything that changes the numbers except k: a
// format version, what this build computes on a fixed small problem (so that
// changed code misses), the points of every map (their bytes), the queries'
// bytes, the map each query searches, and the radius cap. The file holds the
// truth for the largest k asked so far: a request for a k at most that is
// served from its prefix; a larger k recomputes and replaces it. The first
// line repeats the key summary, the second the figures and the payload's size
// and hash; a file that does not match (another data set, tampered with,
// truncated) is reported on stderr and recomputed, never silently reused.
// Writes are atomic (AtomicFile); a write that fails is a warning.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "accuracy/reference_cache.h"
#include "base/vec3.h"
#include "indexes/index.h"

namespace pmlab {

// Bump when the file layout changes: old entries go stale.
constexpr int kGroundTruthCacheVersion = 1;

// $XDG_CACHE_HOME/pmlab/ground-truth, else $HOME/.cache/pmlab/ground-truth;
// "" when neither is set.
std::string default_ground_truth_cache_dir();

// A point set searched by some queries (one map of several, or all points).
struct PointSpan {
  const Vec3f* data = nullptr;
  size_t size = 0;
};

struct TruthRequest {
  std::vector<PointSpan> maps;  // at least one
  const std::vector<Vec3f>* queries = nullptr;
  std::vector<uint32_t> map_of;  // the map of each query; empty: all search map 0
  size_t k = 1;                  // at least 1
  float r2max = 0;               // squared radius cap (infinity: none)
};

struct GroundTruth {
  std::vector<std::vector<Neighbor>> answers;  // per query, sorted by (dist2, id)
  CacheStatus status = CacheStatus::off;       // hit, miss (computed), stale, off
  std::string path;                            // the cache file ("" when off)
  size_t cached_k = 0;                         // the k the file holds (>= the request's)
};

// The truth for the request, from the cache in `cache_dir` when it holds it
// ("" turns the cache off), else computed (in parallel, deterministic) and
// stored. InputError naming the path when a directory or another non-regular
// file sits where the entry goes.
GroundTruth ground_truth(const TruthRequest& request, const std::string& cache_dir);

// The truth computed, no cache.
std::vector<std::vector<Neighbor>> compute_ground_truth(const TruthRequest& request);

}  // namespace pmlab
