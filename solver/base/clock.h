// The one clock for stage timings and progress: seconds on the monotonic clock.
#pragma once
#include <chrono>

namespace rad {

inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace rad
