#include "formfactor/direct_first_source.h"

#include "formfactor/direct_light.h"
#include "formfactor/hidden_elements.h"

#include <future>

#include "base/thread_priority.h"

namespace rad {

DirectFirstSource::DirectFirstSource(const Scene& scene, const Geometry& geometry, std::unique_ptr<FormFactorSource> inner,
                                     std::unique_ptr<RaycastSource> raycast)
    : geo_(geometry), inner_(std::move(inner)), raycast_(std::move(raycast)) {
  emitter_.assign(geometry.patches.size(), 0);
  patchExitance_ = patchExitance(scene, geometry);
  // Without occlusion nothing is hidden (and no rays are cast to find out).
  LitParts lit = raycast_->occlusion() ? litParts(geometry, raycast_->embree()) : litParts(geometry, {}, {});
  for (uint32_t p = 0; p < geometry.patches.size(); ++p) {
    if (lit.partlyHidden[p]) ++partlyHidden_;
    const glm::dvec3& m = patchExitance_[p];
    if (m.x > 0.0 || m.y > 0.0 || m.z > 0.0) emitter_[p] = 1;
  }
  inner_->setLit(lit);
  raycast_->setLit(lit);
  hidden_ = std::move(lit.hidden);  // the rest the sources keep as they need
}

void DirectFirstSource::computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) {
  std::vector<ShooterRequest> direct, other;
  std::vector<size_t> directAt, otherAt;
  for (size_t k = 0; k < shooters.size(); ++k) {
    if (emitter_[shooters[k].patch]) direct.push_back(shooters[k]), directAt.push_back(k);
    else other.push_back(shooters[k]), otherAt.push_back(k);
  }
  // The ray-cast rows are made on the host while the inner source makes the others (on the
  // device): the two share nothing, so the rows are those of making them one after the other.
  std::vector<SparseRow> directRows(direct.size()), otherRows(other.size());
  std::future<void> directDone;
  if (!direct.empty())
    directDone = std::async(std::launch::async, [&] {
      // Below the device's threads where they draw the others (a thread of its own).
      if (raycast_->besideDeviceNice() && !other.empty()) lowerThisThread(raycast_->besideDeviceNice());
      raycast_->computeRows(direct, directRows);
    });
  try {
    if (!other.empty()) inner_->computeRows(other, otherRows);
  } catch (...) {
    if (directDone.valid()) directDone.wait();
    throw;
  }
  if (directDone.valid()) directDone.get();
  for (size_t k = 0; k < direct.size(); ++k) {
    const uint32_t patch = direct[k].patch;
    if (emitter_[patch]) emitterRows_.try_emplace(patch, directRows[k]);  // the first row shot is the direct one
    rows[directAt[k]] = std::move(directRows[k]);
  }
  for (size_t k = 0; k < other.size(); ++k) rows[otherAt[k]] = std::move(otherRows[k]);
}

StageTimes DirectFirstSource::stageTimes() const {
  StageTimes t = inner_->stageTimes();
  for (const auto& [stage, seconds] : raycast_->stageTimes()) t["direct_" + stage] += seconds;
  return t;
}

Counters DirectFirstSource::counters() const {
  Counters c = inner_->counters();
  c["direct_rows"] = raycast_->rowsComputed();
  c["receivers_occluded"] += raycast_->receiversCulled();
  return c;
}

std::vector<glm::dvec3> DirectFirstSource::directIrradiance() const {
  std::vector<glm::dvec3> H(geo_.elements.size(), glm::dvec3(0.0));
  for (const auto& [patch, row] : emitterRows_) {
    const double Ap = geo_.patches[patch].area;
    for (size_t k = 0; k < row.element.size(); ++k) {
      const uint32_t i = row.element[k];
      const double Ai = geo_.elements[i].area;
      if (Ai > 0.0) H[i] += patchExitance_[patch] * (double(row.factor[k]) * Ap / Ai);
    }
  }
  return H;
}

}  // namespace rad
