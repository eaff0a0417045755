#include "solve/progressive.h"
#include "base/clock.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "base/error.h"
#include "solve/rows_in_flight.h"
#include "solve/solver_state.h"

namespace rad {

namespace {
double sum3(const glm::dvec3& v) { return v.x + v.y + v.z; }

// Finite and within what the float outputs hold (NaN fails too).
bool representable(const glm::dvec3& v) {
  return std::abs(v.x) <= FLT_MAX && std::abs(v.y) <= FLT_MAX && std::abs(v.z) <= FLT_MAX;
}

std::string g3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// A row's factors sum to the share of the shooter's power that reaches an element; below this
// the row reaches nothing (a hemicube pixel of a 1024 x 1024 face carries about 1e-6).
constexpr double kNoReceiver = 1e-9;
// More of the emitted power than this escaping through openings is worth a warning.
constexpr double kEscapeWarning = 0.5;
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

double logProgressPercent(double u, double tolerance) {
  if (!(u < 1.0)) return 0.0;
  if (!(u > tolerance) || !(tolerance > 0.0) || !(tolerance < 1.0)) return 100.0;
  return std::clamp(100.0 * std::log(u) / std::log(tolerance), 0.0, 100.0);
}

double remainingSeconds(const std::vector<Progress>& samples, double tolerance) {
  if (samples.size() < 2 || !(tolerance > 0.0)) return -1.0;
  const Progress& last = samples.back();
  if (!(last.unshotFraction > 0.0)) return -1.0;
  if (last.unshotFraction <= tolerance) return 0.0;
  const double half = 0.5 * last.seconds;
  auto mid = std::lower_bound(samples.begin(), samples.end() - 1, half,
                              [](const Progress& p, double t) { return p.seconds < t; });
  const double dt = last.seconds - mid->seconds;
  if (!(dt > 0.0) || !(mid->unshotFraction > 0.0)) return -1.0;
  const double slope = (std::log(last.unshotFraction) - std::log(mid->unshotFraction)) / dt;  // per second
  if (!(slope < 0.0)) return -1.0;
  return (std::log(tolerance) - std::log(last.unshotFraction)) / slope;
}

const SparseRow* RowCache::find(uint32_t patch) {
  auto it = map_.find(patch);
  if (it == map_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return &it->second.row;
}

const SparseRow* RowCache::peek(uint32_t patch) const {
  auto it = map_.find(patch);
  return it == map_.end() ? nullptr : &it->second.row;
}

std::vector<std::pair<uint32_t, SparseRow>> RowCache::take() {
  std::vector<std::pair<uint32_t, SparseRow>> out;
  out.reserve(map_.size());
  for (auto it = lru_.rbegin(); it != lru_.rend(); ++it) out.emplace_back(*it, std::move(map_.at(*it).row));
  map_.clear();
  lru_.clear();
  bytes_ = 0;
  return out;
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

ProgressiveSolver::~ProgressiveSolver() = default;  // waits for a batch in flight

void ProgressiveSolver::begin() {
  inFlight_.reset();
  inFlightFinds_.clear();
  const size_t N = geo_.elements.size();
  B_.assign(N, glm::dvec3(0.0));
  unshot_.assign(N, glm::dvec3(0.0));
  receiver_.resize(N);
  patchUnshotPower_.assign(geo_.patches.size(), 0.0);
  patchShots_.assign(geo_.patches.size(), 0);
  emitted_ = 0.0;
  double rhoArea = 0.0;
  for (size_t i = 0; i < N; ++i) {
    const Element& e = geo_.elements[i];
    const Material& m = scene_.materials[e.material];
    receiver_[i] = {m.reflectance, e.area, e.patch};
    B_[i] = unshot_[i] = m.emission;
    emitted_ += sum3(m.emission) * e.area;
    patchUnshotPower_[e.patch] += sum3(m.emission) * e.area;
    rhoArea += sum3(m.reflectance) / 3.0 * e.area;
  }
  meanReflectance_ = geo_.totalArea > 0 ? rhoArea / geo_.totalArea : 0.0;
  addLightShots();
  shots_ = 0;
  history_.clear();
  escaped_ = 0.0;
  emitterShot_.assign(scene_.surfaces.size(), false);
  emitterReaches_.assign(scene_.surfaces.size(), false);
  if (!(std::abs(emitted_) <= DBL_MAX))
    throw RuntimeError(scene_.file + ": /surfaces: the emitted power (emission x area summed) is " + g3(emitted_) +
                       ", beyond what the solver can hold; scale the emission or the scene down");
  t0_ = now();
}

// The lights shoot first: their irradiance is given per element, so a light's shot is the
// update B_j += rho_j E_j, unshot_j += rho_j E_j; the scene received E_j A_j of its power.
void ProgressiveSolver::addLightShots() {
  lightReceived_ = 0.0;
  emitterPatch_.assign(geo_.patches.size(), 0);
  for (size_t i = 0; i < geo_.elements.size(); ++i)
    if (sum3(scene_.materials[geo_.elements[i].material].emission) > 0.0) emitterPatch_[receiver_[i].patch] = 1;
  if (opt_.lightIrradiance.empty()) return;
  if (opt_.lightIrradiance.size() != geo_.elements.size())
    throw RuntimeError("light irradiance has " + std::to_string(opt_.lightIrradiance.size()) + " values for " +
                       std::to_string(geo_.elements.size()) + " elements");
  for (size_t i = 0; i < geo_.elements.size(); ++i) {
    const glm::dvec3& E = opt_.lightIrradiance[i];
    const Receiver& r = receiver_[i];
    const glm::dvec3 dB = r.rho * E;
    B_[i] += dB;
    unshot_[i] += dB;
    patchUnshotPower_[r.patch] += sum3(dB) * r.area;
    lightReceived_ += sum3(E) * r.area;
  }
  emitted_ += lightReceived_;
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
  // The first of the largest; without interreflection, among the emitting patches only.
  uint32_t best = 0;
  double most = -std::numeric_limits<double>::infinity();
  for (uint32_t p = 0; p < patchUnshotPower_.size(); ++p)
    if (patchUnshotPower_[p] > most && (opt_.interreflection || emitterPatch_[p])) best = p, most = patchUnshotPower_[p];
  return best;
}

// The shooter and the patches with the most unshot power that have no row yet, so the device
// renders many hemicubes per submission; seeds from the running count of requests.
std::vector<ShooterRequest> ProgressiveSolver::batchFor(uint32_t patch) {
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
  return req;
}

const SparseRow& ProgressiveSolver::rowFor(uint32_t patch, SparseRow& scratch) {
  if (inFlight_) {
    if (const SparseRow* r = rowInFlight(patch, false)) return *r;
    takeInFlight();
  }
  if (const SparseRow* r = cache_.find(patch)) return *r;
  std::vector<ShooterRequest> req = batchFor(patch);
  if (opt_.overlap) {
    // The shooter's row comes alone first; the rest in opt_.overlap slices, rendering while it shoots.
    const size_t slice = std::max<size_t>(1, (req.size() - 1 + opt_.overlap - 1) / opt_.overlap);
    inFlight_ = std::make_unique<RowsInFlight>(source_, std::move(req), slice);
    return *rowInFlight(patch, true);
  }
  std::vector<SparseRow> rows(req.size());
  double t = now();
  source_.computeRows(req, rows);
  rowSeconds_ += now() - t;
  rowMakingSeconds_ += now() - t;
  // Insert the others first, the shooter's own row last, so it is the most recently used.
  for (size_t i = rows.size(); i-- > 1;) cache_.insert(req[i].patch, std::move(rows[i]));
  scratch = rows[0];
  cache_.insert(patch, std::move(rows[0]));
  if (const SparseRow* r = cache_.find(patch)) return *r;
  return scratch;  // larger than the whole budget: used once, not kept
}

// A row of the batch in flight, where the cache would hold it had the whole batch gone in at
// once (the others first, the shooter's last: RowCache::insert), else null. Row i goes in before
// rows i-1 .. 0, which stand in front of it in the LRU order, so it is evicted only when it and
// they overflow the budget by themselves: known once rows 0 .. i are made, whatever the others.
// `first`: the shooter's own row for its first shot, used even when it is not kept.
const SparseRow* ProgressiveSolver::rowInFlight(uint32_t patch, bool first) {
  const std::vector<ShooterRequest>& req = inFlight_->requests();
  size_t i = 0;
  while (i < req.size() && req[i].patch != patch) ++i;
  if (i == req.size()) return nullptr;
  double t = now();
  inFlight_->wait(i);
  rowSeconds_ += now() - t;
  const size_t budget = opt_.budgetBytes;
  size_t held = inFlight_->row(i).bytes();
  for (size_t j = 0; j < i && held <= budget; ++j)
    if (const size_t b = inFlight_->row(j).bytes(); b <= budget) held += b;
  if (held > budget && !first) return nullptr;
  inFlightFinds_.push_back(patch);
  return &inFlight_->row(i);
}

// Waits for the batch in flight and puts it into the cache as making it at once would have:
// the others first, the shooter's row last, then the lookups made since, in order.
void ProgressiveSolver::takeInFlight() {
  if (!inFlight_) return;
  double t = now();
  inFlight_->waitAll();
  rowSeconds_ += now() - t;
  rowMakingSeconds_ += inFlight_->workSeconds();
  const std::vector<ShooterRequest>& req = inFlight_->requests();
  for (size_t i = req.size(); i-- > 0;) cache_.insert(req[i].patch, std::move(inFlight_->row(i)));
  for (uint32_t patch : inFlightFinds_) cache_.find(patch);
  inFlight_.reset();
  inFlightFinds_.clear();
}

// The near entries' shots (into nearShot_) from the shooter's elements' unshot power
// (elementPower_), and the factor by which the far entries' share of the patch's power must
// scale so that the shot delivers what the patch-mean would: power x the row's sum.
// The near weights send each part of the patch its own near-field share, but a far receiver
// sees the patch's mean; where the parts differ (a patch's elements dark beside a wall, which
// they see more of than the rest do), uncorrected, the shot lost 0.25-0.4% of the power in a
// closed Cornell box. The far entries take the difference: the near ones are where the
// weights are exact. Where the far ones would have to more than double or halve (almost all
// of the row near), the near ones are scaled instead.
glm::dvec3 ProgressiveSolver::nearFieldShots(const SparseRow& row, const glm::dvec3& power) {
  nearShot_.assign(row.nearAt.size(), glm::dvec3(0.0));
  glm::dvec3 nearDelivered(0.0);
  double nearSum = 0.0, farSum = 0.0;
  for (size_t k = 0, n = 0; k < row.element.size(); ++k) {
    const double F = double(row.factor[k]);
    if (n < row.nearAt.size() && row.nearAt[n] == k) {
      const float* w = row.nearWeight.data() + n * row.shooterElements;
      glm::dvec3 shot(0.0);
      for (uint32_t e = 0; e < row.shooterElements; ++e) shot += double(w[e]) * elementPower_[e];
      nearShot_[n++] = shot;
      nearDelivered += F * shot, nearSum += F;
    } else {
      farSum += F;
    }
  }
  glm::dvec3 farScale(1.0), nearScale(1.0);
  bool farTakes = true;
  for (int c = 0; c < 3; ++c) {
    if (!(power[c] > 0.0) || !(nearDelivered[c] > 0.0)) continue;
    if (farSum > 0.0) farScale[c] = (power[c] * (nearSum + farSum) - nearDelivered[c]) / (power[c] * farSum);
    farTakes = farTakes && farSum > 0.0 && farScale[c] >= 0.5 && farScale[c] <= 2.0;
    nearScale[c] = power[c] * nearSum / nearDelivered[c];
  }
  if (farTakes) return farScale;
  for (glm::dvec3& s : nearShot_) s *= nearScale;
  return glm::dvec3(1.0);
}

void ProgressiveSolver::shoot(uint32_t patchId, const SparseRow& row) {
  const Patch& p = geo_.patches[patchId];
  // The patch shoots its area-weighted unshot radiosity.
  glm::dvec3 power(0.0);
  bool emits = false;
  // The weights' groups of the shooter's elements (SparseRow::shooterGroup): the elements
  // themselves, or groups of them.
  const bool grouped = !row.shooterGroup.empty();
  const bool resolved = !row.nearAt.empty() && (grouped ? row.shooterGroup.size() == p.elementCount
                                                        : row.shooterElements == p.elementCount);
  elementPower_.assign(resolved ? row.shooterElements : 0, glm::dvec3(0.0));
  for (uint32_t e = p.firstElement; e < p.firstElement + p.elementCount; ++e) {
    const glm::dvec3 elementPower = unshot_[e] * receiver_[e].area;
    power += elementPower;
    if (resolved) {
      const uint32_t g = grouped ? row.shooterGroup[e - p.firstElement] : e - p.firstElement;
      if (g < elementPower_.size()) elementPower_[g] += elementPower;
    }
    unshot_[e] = glm::dvec3(0.0);
    emits = emits || sum3(scene_.materials[geo_.elements[e].material].emission) > 0.0;
  }
  patchUnshotPower_[patchId] = 0.0;
  ++patchShots_[patchId];
  // Element j receives rho_j * dB_i * F_ij * A_i / A_j; a near entry resolved over the
  // shooter's elements (SparseRow::nearAt) takes their unshot power where they are, the far
  // ones the patch's (scaled by nearFieldShots so that the shot conserves power).
  const glm::dvec3 farPower = resolved ? power * nearFieldShots(row, power) : power;
  double rowSum = 0.0;
  size_t bad = SIZE_MAX, near = 0;
  for (size_t k = 0; k < row.element.size(); ++k) {
    uint32_t j = row.element[k];
    rowSum += double(row.factor[k]);
    const Receiver& r = receiver_[j];
    const double area = r.area;
    glm::dvec3 shot = farPower;
    if (resolved && near < row.nearAt.size() && row.nearAt[near] == k) shot = nearShot_[near++];
    if (!(area > 0.0)) continue;
    glm::dvec3 dB = r.rho * shot * (double(row.factor[k]) / area);
    B_[j] += dB;
    unshot_[j] += dB;
    patchUnshotPower_[r.patch] += sum3(dB) * area;
    if (!representable(B_[j]) && bad == SIZE_MAX) bad = k;
  }
  ++shots_;
  if (bad != SIZE_MAX || !representable(power) || !std::isfinite(rowSum)) {
    const Surface& from = scene_.surfaces[p.surface];
    std::string what = "shot " + std::to_string(shots_) + " (patch " + std::to_string(patchId) + " of surface '" +
                       from.name + "' " + from.jsonPath + ")";
    if (bad != SIZE_MAX) {
      const uint32_t j = row.element[bad];
      const Surface& to = scene_.surfaces[geo_.elements[j].surface];
      const glm::dvec3& b = B_[j];
      what += " made the radiosity of element " + std::to_string(j) + " of surface '" + to.name + "' " +
              to.jsonPath + " (" + g3(b.x) + ", " + g3(b.y) + ", " + g3(b.z) + ")";
    } else {
      what += " shot power (" + g3(power.x) + ", " + g3(power.y) + ", " + g3(power.z) + ") with a row summing to " +
              g3(rowSum);
    }
    throw RuntimeError(scene_.file + ": " + what +
                       ": not finite or beyond the 3.4e38 that float outputs hold; the result would be "
                       "nonsense, so nothing was written (scale the emission down)");
  }
  escaped_ += sum3(power) * std::max(0.0, 1.0 - rowSum);
  if (emits) {
    emitterShot_[p.surface] = true;
    if (rowSum > kNoReceiver) emitterReaches_[p.surface] = true;
  }
}

bool ProgressiveSolver::step() {
  if (emitted_ <= 0.0 || geo_.patches.empty()) return false;
  if (unshotFraction() < opt_.tolerance || shots_ >= opt_.maxShots) return false;
  uint32_t patch = pickShooter();
  if (!opt_.interreflection && !(emitterPatch_[patch] && patchUnshotPower_[patch] > 0.0)) return false;
  SparseRow scratch;
  const SparseRow& row = rowFor(patch, scratch);
  double t = now();
  shoot(patch, row);
  shootSeconds_ += now() - t;
  // While a batch is in flight its worker owns the source: the count it saw last.
  const uint64_t made = inFlight_ ? inFlight_->rowsComputed() : source_.rowsComputed();
  Progress pr{shots_, rowsBase_ + made, unshotFraction(), now() - t0_, false};
  history_.push_back(pr);
  if (opt_.onShot) opt_.onShot(pr);
  return true;
}

Solution ProgressiveSolver::finish(StopReason reason) {
  takeInFlight();
  Solution s;
  s.B = B_;
  s.unshot = unshot_;
  s.shots = shots_;
  s.rowsComputed = source_.rowsComputed();
  s.unshotFraction = unshotFraction();
  s.emittedPower = emitted_;
  s.lightPower = lightReceived_;
  s.reason = reason;
  s.shootSeconds = shootSeconds_;
  s.rowSeconds = rowSeconds_;
  s.rowMakingSeconds = rowMakingSeconds_;
  s.matrixBytes = cache_.bytes();
  s.matrixPeakBytes = cache_.peakBytes();
  s.rowEvictions = cache_.evictions();
  s.history = history_;
  s.patchShots = patchShots_;
  s.escapedPower = escaped_;
  for (size_t i = 0; i < scene_.surfaces.size(); ++i)
    if (emitterShot_[i] && !emitterReaches_[i])
      s.warnings.push_back(scene_.file + ": " + scene_.surfaces[i].jsonPath + ": emitter surface '" +
                           scene_.surfaces[i].name +
                           "' reaches no receiver: its form factors sum to about 0 (it faces away from the scene "
                           "or lies outside it), so its light is lost");
  if (emitted_ > 0.0 && escaped_ > kEscapeWarning * emitted_) {
    const double absorbed = emitted_ - escaped_ - std::accumulate(patchUnshotPower_.begin(), patchUnshotPower_.end(), 0.0);
    s.warnings.push_back(scene_.file + ": /surfaces: " + g3(100.0 * escaped_ / emitted_) +
                         "% of the emitted power leaves the scene through openings (1 - absorbed/emitted = " +
                         g3(1.0 - absorbed / emitted_) + "); is the room closed?");
  }
  if (opt_.onShot) opt_.onShot(Progress{shots_, rowsBase_ + s.rowsComputed, s.unshotFraction, now() - t0_, true});
  return s;
}

void ProgressiveSolver::restore(const SolverState& st) {
  begin();
  if (st.B.size() != B_.size() || st.unshot.size() != B_.size() || st.patchUnshotPower.size() != geo_.patches.size() ||
      st.emitterShot.size() != emitterShot_.size() || st.emitterReaches.size() != emitterReaches_.size())
    throw InputError(scene_.file + ": the state to resume from holds another mesh (" + std::to_string(st.B.size()) +
                     " elements, " + std::to_string(B_.size()) + " here)");
  B_ = st.B;
  unshot_ = st.unshot;
  patchUnshotPower_ = st.patchUnshotPower;
  shots_ = st.shots;
  rowRequests_ = st.rowRequests;
  rowsBase_ = st.rowsComputed;
  escaped_ = st.escaped;
  history_ = st.history;
  for (size_t i = 0; i < emitterShot_.size(); ++i) emitterShot_[i] = st.emitterShot[i], emitterReaches_[i] = st.emitterReaches[i];
  for (const auto& [patch, row] : st.rows) cache_.insert(patch, row);  // least recently used first
  // Times go on from where the saved solve stopped, so convergence.csv reads as one solve.
  if (!history_.empty()) t0_ = now() - history_.back().seconds;
}

SolverState ProgressiveSolver::saveState(StopReason reason) const {
  SolverState st = stateWithoutRows(reason);
  // Least recently used first: inserted in this order, a cache is in the same order again.
  const std::vector<uint32_t> cached = cache_.patches();
  for (auto it = cached.rbegin(); it != cached.rend(); ++it) st.rows.emplace_back(*it, *cache_.peek(*it));
  return st;
}

SolverState ProgressiveSolver::takeState(StopReason reason) {
  SolverState st = stateWithoutRows(reason);
  st.rows = cache_.take();
  return st;
}

SolverState ProgressiveSolver::stateWithoutRows(StopReason reason) const {
  // A batch in flight is neither in the cache nor free of its worker: finish() takes it in.
  if (inFlight_) throw std::logic_error("ProgressiveSolver::saveState with rows in flight: call finish() first");
  SolverState st;
  st.B = B_;
  st.unshot = unshot_;
  st.patchUnshotPower = patchUnshotPower_;
  st.shots = shots_;
  st.rowRequests = rowRequests_;
  st.rowsComputed = rowsBase_ + source_.rowsComputed();
  st.escaped = escaped_;
  st.reason = reason;
  st.history = history_;
  st.emitterShot.assign(emitterShot_.begin(), emitterShot_.end());
  st.emitterReaches.assign(emitterReaches_.begin(), emitterReaches_.end());
  return st;
}

Solution ProgressiveSolver::solve() {
  if (opt_.resume) restore(*opt_.resume);
  else begin();
  if (emitted_ <= 0.0) return finish(StopReason::NoEnergy);
  while (true) {
    if (opt_.stop && opt_.stop->load()) return finish(StopReason::Interrupted);
    if (!step()) break;
  }
  return finish(unshotFraction() < opt_.tolerance ? StopReason::Converged : StopReason::MaxShots);
}

}  // namespace rad
