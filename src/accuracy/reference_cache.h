// A disk cache of reference results (reference.h), which take minutes where
// the photon maps take seconds: one file per key, in
// $XDG_CACHE_HOME/pmlab/references (else $HOME/.cache/pmlab/references), so
// that fresh checkouts and other worktrees reuse them.
//
// The key hashes (FNV-1a 64) everything that changes the numbers: a format
// version (bumped when the layout changes), what this build's estimator
// computes on a fixed small problem (so that changed code misses), the loaded scene (welded
// positions, polygons, materials, the recentring offset: not the file name),
// the sample set (every query as read and its file's rows; or the camera and
// image size) and the parameters (paths, seed, max depth). The file name is
// the key; its first line repeats the whole key summary, its second the
// computation's figures and the payload's size and hash. A file whose summary
// or payload does not match (another scene copied there, tampered with,
// truncated, unparsable, another count) is reported on stderr and recomputed:
// never silently reused. Writes are atomic (AtomicFile).
#pragma once

#include <optional>
#include <string>

#include "accuracy/reference.h"
#include "photon/irradiance.h"
#include "scene/camera.h"
#include "scene/mesh.h"

namespace pmlab {

// Bump when the file layout changes: old entries go stale. (A change of the
// estimator's numbers changes the keys by itself: reference_cache.cpp.)
constexpr int kReferenceCacheVersion = 1;

// $XDG_CACHE_HOME/pmlab/references when XDG_CACHE_HOME is set and non-empty,
// else $HOME/.cache/pmlab/references; "" when neither is set.
std::string default_reference_cache_dir();

struct ReferenceKey {
  std::string hex;  // 16 hex digits: the file name (plus ".ref")
  std::string
      summary;       // "key=<hex> version=.. kind=.. scene=<hex> ... paths=.. seed=.. max_depth=.."
  size_t count = 0;  // values the entry must hold (points or pixels)
};

// The key of E_ind at these queries (SurfaceQuery as read, and the file's
// rows, extra columns included).
ReferenceKey points_key(const Mesh& mesh, const std::vector<SurfaceQuery>& queries,
                        const std::vector<std::vector<std::string>>& rows,
                        const ReferenceParams& params);
// The key of an image.
ReferenceKey image_key(const Mesh& mesh, const Camera& camera, int width, int height,
                       const ReferenceParams& params);

enum class CacheStatus { off, hit, miss, stale };
const char* cache_status_name(CacheStatus status);  // "off", "hit", "miss", "stale"

class ReferenceCache {
 public:
  // dir "" turns the cache off.
  explicit ReferenceCache(std::string dir) : dir_(std::move(dir)) {}
  bool enabled() const { return !dir_.empty(); }
  std::string path(const ReferenceKey& key) const;  // "" when off

  // The entry for key, if there is a valid one. `status` becomes hit, miss
  // (no file) or stale (an invalid file, reported on stderr), or off.
  // InputError naming the path when a directory (or another non-regular
  // file) sits there: it cannot be read, nor replaced.
  std::optional<ReferenceResult> load(const ReferenceKey& key, CacheStatus& status) const;

  // Writes the entry (creating the directory). A failure is a warning on
  // stderr, not an error: the result is still good.
  void store(const ReferenceKey& key, const ReferenceResult& result) const;

 private:
  std::string dir_;
};

}  // namespace pmlab
