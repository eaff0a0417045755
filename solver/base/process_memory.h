// Peak resident memory of this process since the last reset (Linux: VmHWM, reset by writing
// 5 to /proc/self/clear_refs; never reset, it is getrusage's ru_maxrss). resetPeakRss returns
// false where the kernel does not allow it; peakRssBytes falls back to ru_maxrss where /proc
// is missing. run.json's "peak_host_bytes" and bench's "peak_rss_bytes".
#pragma once
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace rad {

inline bool resetPeakRss() {
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

inline uint64_t peakRssBytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return uint64_t(std::stoull(line.substr(6))) * 1024;  // kB
  rusage u{};
  return getrusage(RUSAGE_SELF, &u) == 0 ? uint64_t(u.ru_maxrss) * 1024 : 0;  // kB on Linux
}

// glibc gives a thread arena's freed top back to the kernel (madvise) as soon as it passes
// 128 KiB, and serves blocks over a threshold of 128 KiB to 32 MiB with mmap, so memory that
// the solve frees and takes again every batch (lavapipe's bins, rows, ray buffers) is faulted
// in and zeroed again each time: the Cornell bake on lavapipe spent 0.4-0.8 s of its 5 s of
// CPU in the kernel so, 0.2-0.3 s with these (bench/RESULTS.md, "Fixed costs off the critical
// path"). Freed memory is kept up to 256 MiB at each arena's top, blocks under 32 MiB come
// from the arenas. Called first thing in main; nothing computed depends on it.
inline void keepFreedMemory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace rad
