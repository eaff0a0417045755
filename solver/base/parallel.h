// The one parallel-for: tasks [0, count) taken in order from a shared counter by `workers`
// threads (the caller is one of them), so uneven tasks balance themselves.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

namespace rad {

inline unsigned hardwareThreads() { return std::max(1u, std::thread::hardware_concurrency()); }

inline void parallelFor(size_t count, const std::function<void(size_t)>& fn, unsigned workers = hardwareThreads()) {
  workers = unsigned(std::min<size_t>(std::max(1u, workers), count));
  std::atomic<size_t> next{0};
  auto loop = [&] {
    for (size_t t; (t = next.fetch_add(1)) < count;) fn(t);
  };
  if (workers <= 1) return loop();
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < workers; ++k) pool.emplace_back(loop);
  loop();
  for (auto& th : pool) th.join();
}

}  // namespace rad
