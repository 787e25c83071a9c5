#pragma once
/// @file
/// @brief Progress callback used by long-running work (capture, encoding, datasets).

#include <functional>
#include <string_view>

namespace il {

/// Called with the stage name and the fraction done in [0, 1]. May be empty.
/// Called from the thread that runs the work, never from TBB worker threads.
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

inline void report(const ProgressFn& fn, std::string_view stage, double fraction) {
  if (fn) fn(stage, fraction);
}

}  // namespace il
