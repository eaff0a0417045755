#include "solve/progressive.h"
#include "base/clock.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace rad {

namespace {
double sum3(const glm::dvec3& v) { return v.x + v.y + v.z; }
}  // namespace

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::Converged: return "converged";
    case StopReason::MaxShots: return "max_shots";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::NoEnergy: return "no_energy";
  }
  return "unknown";
}

const SparseRow* RowCache::find(uint32_t patch) {
  auto it = map_.find(patch);
  if (it == map_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return &it->second.row;
}

void RowCache::insert(uint32_t patch, SparseRow row) {
  size_t b = row.bytes();
  if (b > budget_) return;
  if (auto it = map_.find(patch); it != map_.end()) {
    bytes_ -= it->second.row.bytes();
    lru_.erase(it->second.lru);
    map_.erase(it);
  }
  while (bytes_ + b > budget_ && !lru_.empty()) {
    uint32_t victim = lru_.back();
    lru_.pop_back();
    auto it = map_.find(victim);
    bytes_ -= it->second.row.bytes();
    map_.erase(it);
    ++evictions_;
  }
  lru_.push_front(patch);
  map_.emplace(patch, Entry{std::move(row), lru_.begin()});
  bytes_ += b;
  peak_ = std::max(peak_, bytes_);
}

ProgressiveSolver::ProgressiveSolver(const Scene& scene, const Geometry& geometry, FormFactorSource& source,
                                     SolveOptions options)
    : scene_(scene), geo_(geometry), source_(source), opt_(std::move(options)), cache_(opt_.budgetBytes) {}

void ProgressiveSolver::begin() {
  const size_t N = geo_.elements.size();
  B_.assign(N, glm::dvec3(0.0));
  unshot_.assign(N, glm::dvec3(0.0));
  rho_.resize(N);
  area_.resize(N);
  patchOf_.resize(N);
  patchUnshotPower_.assign(geo_.patches.size(), 0.0);
  emitted_ = 0.0;
  double rhoArea = 0.0;
  for (size_t i = 0; i < N; ++i) {
    const Element& e = geo_.elements[i];
    const Material& m = scene_.materials[e.material];
    rho_[i] = m.reflectance;
    area_[i] = e.area;
    patchOf_[i] = e.patch;
    B_[i] = unshot_[i] = m.emission;
    emitted_ += sum3(m.emission) * e.area;
    patchUnshotPower_[e.patch] += sum3(m.emission) * e.area;
    rhoArea += sum3(m.reflectance) / 3.0 * e.area;
  }
  meanReflectance_ = geo_.totalArea > 0 ? rhoArea / geo_.totalArea : 0.0;
  shots_ = 0;
  history_.clear();
  t0_ = now();
}

double ProgressiveSolver::unshotFraction() const {
  if (emitted_ <= 0.0) return 0.0;
  double u = std::accumulate(patchUnshotPower_.begin(), patchUnshotPower_.end(), 0.0);
  return std::max(0.0, u) / emitted_;
}

glm::dvec3 ProgressiveSolver::ambient() const {
  if (geo_.totalArea <= 0.0 || meanReflectance_ >= 1.0) return glm::dvec3(0.0);
  glm::dvec3 u(0.0);
  for (size_t i = 0; i < unshot_.size(); ++i) u += unshot_[i] * geo_.elements[i].area;
  // Interreflection factor 1 / (1 - mean reflectance) (Cohen et al. 1988, section 4).
  return u / geo_.totalArea / (1.0 - meanReflectance_);
}

uint32_t ProgressiveSolver::pickShooter() const {
  uint32_t best = 0;
  for (uint32_t p = 1; p < patchUnshotPower_.size(); ++p)
    if (patchUnshotPower_[p] > patchUnshotPower_[best]) best = p;
  return best;
}

const SparseRow& ProgressiveSolver::rowFor(uint32_t patch, SparseRow& scratch) {
  if (const SparseRow* r = cache_.find(patch)) return *r;
  // Not cached: compute a batch of the patches with the most unshot power that have no row yet,
  // so the device renders many hemicubes per submission.
  size_t batch = std::max<size_t>(1, opt_.batch ? opt_.batch : source_.preferredBatch());
  std::vector<uint32_t> order;
  order.reserve(geo_.patches.size());
  for (uint32_t p = 0; p < geo_.patches.size(); ++p)
    if (p != patch && patchUnshotPower_[p] > 0.0 && !cache_.contains(p)) order.push_back(p);
  size_t extra = std::min(order.size(), batch - 1);
  std::partial_sort(order.begin(), order.begin() + extra, order.end(),
                    [&](uint32_t a, uint32_t b) { return patchUnshotPower_[a] > patchUnshotPower_[b]; });
  std::vector<ShooterRequest> req;
  req.push_back({patch, opt_.seed * 0x100000001B3ull + rowRequests_++});
  for (size_t i = 0; i < extra; ++i) req.push_back({order[i], opt_.seed * 0x100000001B3ull + rowRequests_++});
  std::vector<SparseRow> rows(req.size());
  double t = now();
  source_.computeRows(req, rows);
  rowSeconds_ += now() - t;
  // Insert the others first, the shooter's own row last, so it is the most recently used.
  for (size_t i = rows.size(); i-- > 1;) cache_.insert(req[i].patch, std::move(rows[i]));
  scratch = rows[0];
  cache_.insert(patch, std::move(rows[0]));
  if (const SparseRow* r = cache_.find(patch)) return *r;
  return scratch;  // larger than the whole budget: used once, not kept
}

void ProgressiveSolver::shoot(uint32_t patchId, const SparseRow& row) {
  const Patch& p = geo_.patches[patchId];
  // The patch shoots its area-weighted unshot radiosity.
  glm::dvec3 power(0.0);
  for (uint32_t e = p.firstElement; e < p.firstElement + p.elementCount; ++e) {
    power += unshot_[e] * geo_.elements[e].area;
    unshot_[e] = glm::dvec3(0.0);
  }
  patchUnshotPower_[patchId] = 0.0;
  // Element j receives rho_j * dB_i * F_ij * A_i / A_j.
  for (size_t k = 0; k < row.element.size(); ++k) {
    uint32_t j = row.element[k];
    const double area = area_[j];
    if (!(area > 0.0)) continue;
    glm::dvec3 dB = rho_[j] * power * (double(row.factor[k]) / area);
    B_[j] += dB;
    unshot_[j] += dB;
    patchUnshotPower_[patchOf_[j]] += sum3(dB) * area;
  }
  ++shots_;
}

bool ProgressiveSolver::step() {
  if (emitted_ <= 0.0 || geo_.patches.empty()) return false;
  if (unshotFraction() < opt_.tolerance || shots_ >= opt_.maxShots) return false;
  uint32_t patch = pickShooter();
  SparseRow scratch;
  const SparseRow& row = rowFor(patch, scratch);
  double t = now();
  shoot(patch, row);
  shootSeconds_ += now() - t;
  Progress pr{shots_, source_.rowsComputed(), unshotFraction(), now() - t0_, false};
  history_.push_back(pr);
  if (opt_.onShot) opt_.onShot(pr);
  return true;
}

Solution ProgressiveSolver::finish(StopReason reason) {
  Solution s;
  s.B = B_;
  s.unshot = unshot_;
  s.shots = shots_;
  s.rowsComputed = source_.rowsComputed();
  s.unshotFraction = unshotFraction();
  s.emittedPower = emitted_;
  s.reason = reason;
  s.shootSeconds = shootSeconds_;
  s.rowSeconds = rowSeconds_;
  s.matrixBytes = cache_.bytes();
  s.matrixPeakBytes = cache_.peakBytes();
  s.rowEvictions = cache_.evictions();
  s.history = history_;
  if (opt_.onShot) opt_.onShot(Progress{shots_, s.rowsComputed, s.unshotFraction, now() - t0_, true});
  return s;
}

Solution ProgressiveSolver::solve() {
  begin();
  if (emitted_ <= 0.0) return finish(StopReason::NoEnergy);
  while (true) {
    if (opt_.stop && opt_.stop->load()) return finish(StopReason::Interrupted);
    if (!step()) break;
  }
  return finish(unshotFraction() < opt_.tolerance ? StopReason::Converged : StopReason::MaxShots);
}

}  // namespace rad
