#include "batch_plan.h"

#include <algorithm>
#include <cmath>

namespace rad {

uint32_t hemicubeBatch(const BatchLimits& l) {
  const uint64_t perHemicube = uint64_t(l.resolution) * l.resolution * 5 * 8;
  const uint64_t elements = std::max(l.elements, 1u);
  uint32_t fit = uint32_t(std::min<uint64_t>(std::max<uint64_t>(1, l.itemBudgetBytes / perHemicube), UINT32_MAX));
  const uint32_t memoryFit =
      l.deviceLocalHeap ? uint32_t(std::clamp<uint64_t>(l.deviceLocalHeap / 2 / (16 * elements), 1, 65535)) : 65535;
  fit = std::min({fit, l.maxImageArrayLayers / 5, l.maxRowsForBuffers, memoryFit, l.requested ? l.requested : 32u});
  return std::max(fit, 1u);
}

uint32_t hemicubesPerSubmission(uint32_t batch, double secondsPerHemicube, double targetSeconds, uint32_t probe) {
  batch = std::max(batch, 1u);
  if (!(secondsPerHemicube > 0.0) || !std::isfinite(secondsPerHemicube)) return std::clamp(probe, 1u, batch);
  double n = std::floor(targetSeconds / secondsPerHemicube);
  if (!(n >= 1.0)) return 1;  // one hemicube alone is over the target: it cannot be split further
  return n >= double(batch) ? batch : uint32_t(n);
}

uint32_t hemicubesPerSubmission(uint32_t batch, uint32_t samples, double secondsPerHemicube, double targetSeconds) {
  samples = std::max(samples, 1u);
  const uint32_t shooters = std::max(batch / samples, 1u);
  const double perShooter = secondsPerHemicube * samples;
  return samples * hemicubesPerSubmission(shooters, perShooter, targetSeconds, 2);
}

}  // namespace rad
