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

}  // namespace rad
