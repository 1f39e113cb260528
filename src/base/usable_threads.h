#pragma once
// The threads TBB will run a parallel loop started here on: the current
// arena's size, capped by max_allowed_parallelism. (this_task_arena::
// max_concurrency alone ignores a global_control that lowers the limit.)
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>

namespace pmlab {

inline size_t usable_threads() {
  const size_t arena = size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  const size_t allowed =
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::max<size_t>(1, std::min(arena, allowed));
}

}  // namespace pmlab
