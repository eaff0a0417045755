// The stop request a signal handler sets (SIGINT, SIGTERM), polled by the long loops of
// loading, meshing and shooting, so that a bake can be interrupted at any stage. One flag for
// the process: signals are per process, and the handler may only store to a lock-free atomic.
#pragma once
#include <atomic>
#include <string>

#include "base/error.h"

namespace rad {

// Non-zero: the signal number that asked to stop.
inline std::atomic<int>& stopRequest() {
  static std::atomic<int> flag{0};
  return flag;
}

// Stopped before there was a result to write: exit 1, outputs untouched.
struct Interrupted : RuntimeError {
  using RuntimeError::RuntimeError;
};

// Throws Interrupted naming `stage` ("loading the scene") when a stop was requested.
inline void throwIfStopped(const char* stage) {
  if (int sig = stopRequest().load(std::memory_order_relaxed))
    throw Interrupted("interrupted by signal " + std::to_string(sig) + " while " + stage +
                      "; no outputs were written (earlier ones are as they were)");
}

}  // namespace rad
