#include "unique.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <mutex>
#include <unordered_map>

namespace rad::vk {

namespace {
constexpr int kKinds = int(Kind::Count);
std::array<std::atomic<int64_t>, kKinds> live{};
std::atomic<int64_t> failAt{0};  // creations until the injected failure; 0: none

struct MemoryLedger {
  std::mutex mutex;
  std::unordered_map<VkDeviceMemory, uint64_t> sizes;
  uint64_t bytes = 0, peak = 0;
};
MemoryLedger& ledger() {
  static MemoryLedger l;
  return l;
}
}  // namespace

uint64_t deviceMemoryBytes() {
  std::lock_guard lock(ledger().mutex);
  return ledger().bytes;
}

uint64_t peakDeviceMemoryBytes() {
  std::lock_guard lock(ledger().mutex);
  return ledger().peak;
}

void resetPeakDeviceMemory() {
  std::lock_guard lock(ledger().mutex);
  ledger().peak = ledger().bytes;
}

void detail::memoryAllocated(VkDeviceMemory m, uint64_t bytes) {
  MemoryLedger& l = ledger();
  std::lock_guard lock(l.mutex);
  l.sizes[m] = bytes;
  l.bytes += bytes;
  l.peak = std::max(l.peak, l.bytes);
}

void detail::memoryFreed(VkDeviceMemory m) {
  MemoryLedger& l = ledger();
  std::lock_guard lock(l.mutex);
  auto it = l.sizes.find(m);
  if (it == l.sizes.end()) return;
  l.bytes -= it->second;
  l.sizes.erase(it);
}

const char* kindName(Kind k) {
  static const char* names[kKinds] = {"buffer",         "device memory",         "image",           "image view",
                                      "shader module",  "pipeline",              "pipeline layout", "descriptor set layout",
                                      "descriptor pool", "command pool",         "fence",           "query pool",
                                      "sampler"};
  return int(k) >= 0 && int(k) < kKinds ? names[int(k)] : "?";
}

int64_t liveObjects(Kind k) { return live[size_t(k)].load(); }

int64_t liveObjects() {
  int64_t n = 0;
  for (const auto& c : live) n += c.load();
  return n;
}

void detail::countCreated(Kind k) { ++live[size_t(k)]; }
void detail::countDestroyed(Kind k) { --live[size_t(k)]; }

void failCreationAfter(int64_t n) { failAt = n > 0 ? n : 0; }

bool injectedCreationFailure() {
  int64_t left = failAt.load();
  while (left > 0 && !failAt.compare_exchange_weak(left, left - 1)) {
  }
  return left == 1;
}

}  // namespace rad::vk
