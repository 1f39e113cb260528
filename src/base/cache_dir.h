// Where pmlab's disk caches live: $XDG_CACHE_HOME/pmlab/<leaf> when
// XDG_CACHE_HOME is set and non-empty, else $HOME/.cache/pmlab/<leaf>, so
// that fresh checkouts and other worktrees share them (the reference cache,
// accuracy/reference_cache.h; the ground truth, study/ground_truth.h).
#pragma once

#include <string>

namespace pmlab {

// "" when neither variable is set (the cache is then off).
std::string user_cache_dir(const std::string& leaf);

}  // namespace pmlab
