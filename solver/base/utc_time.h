// The wall-clock time for records (run.json, results.json); stage timings use base/clock.h.
#pragma once
#include <ctime>
#include <string>

namespace rad {

// The wall-clock time, UTC, as run.json and results.json record it: "2026-12-17T18:35:00Z".
inline std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace rad
