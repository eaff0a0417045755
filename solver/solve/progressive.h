// Progressive refinement radiosity (Cohen, Chen, Wallace & Greenberg 1988): shoot the patch
// with the most unshot power, over and over, until the unshot power is small. Rows come from a
// FormFactorSource in batches and are kept in a RowCache, so a patch that shoots again reuses
// its row instead of rendering again.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/form_factors.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace rad {

struct SolverState;  // solve/solver_state.h
class RowsInFlight;  // solve/rows_in_flight.h

// Sparse rows under a byte budget, least recently used evicted first.
class RowCache {
 public:
  explicit RowCache(size_t budgetBytes) : budget_(budgetBytes) {}
  const SparseRow* find(uint32_t patch);  // marks it used
  bool contains(uint32_t patch) const { return map_.count(patch) != 0; }
  // Stores the row unless it alone exceeds the budget; evicts others to make room.
  void insert(uint32_t patch, SparseRow row);
  size_t bytes() const { return bytes_; }
  size_t peakBytes() const { return peak_; }
  size_t size() const { return map_.size(); }
  uint64_t evictions() const { return evictions_; }
  std::vector<uint32_t> patches() const { return {lru_.begin(), lru_.end()}; }  // most recent first
  const SparseRow* peek(uint32_t patch) const;  // without marking it used
  // Every row, least recently used first, moved out: the cache is empty after.
  std::vector<std::pair<uint32_t, SparseRow>> take();

 private:
  struct Entry {
    SparseRow row;
    std::list<uint32_t>::iterator lru;
  };
  size_t budget_;
  size_t bytes_ = 0, peak_ = 0;
  uint64_t evictions_ = 0;
  std::list<uint32_t> lru_;  // front = most recent
  std::unordered_map<uint32_t, Entry> map_;
};

struct Progress {
  int64_t shots = 0;
  uint64_t rowsComputed = 0;   // hemicubes rendered (or ray-cast rows)
  double unshotFraction = 1.0; // unshot power / emitted power
  double seconds = 0.0;        // since the solve began
  bool final = false;          // the last report of the solve
};

// How far a solve is on a log scale of the unshot fraction, which falls about exponentially
// (1 at the start, `tolerance` at the end): 100 ln(u) / ln(tolerance), in [0, 100].
double logProgressPercent(double unshotFraction, double tolerance);
// Seconds left to the tolerance at the convergence rate measured from `samples` (in time
// order): the slope of ln(u) between the last sample and the one nearest half its time.
// Negative when it cannot be told yet (fewer than two samples, no decrease).
double remainingSeconds(const std::vector<Progress>& samples, double tolerance);

struct SolveOptions {
  double tolerance = 1e-3;
  int64_t maxShots = 200000;
  size_t budgetBytes = size_t(512) << 20;
  uint64_t seed = 1;
  size_t batch = 0;  // 0: the source's preferred batch
  std::function<void(const Progress&)> onShot;  // called after every shot and at the end
  const std::atomic<int>* stop = nullptr;       // non-zero (set by a signal handler): stop early
  // Set: solve() goes on from this state (solve/solver_state.h, checked against the scene by
  // the caller) instead of from the emission, with the rows it had cached, so the shots that
  // follow are those the straight solve would have made, and none of its rows is made again.
  const SolverState* resume = nullptr;
  // Per element, the irradiance E_j the lights' first shots delivered (formfactor/
  // light_irradiance.h); empty: no lights. B_j and unshot_j start with rho_j E_j added, and
  // the emitted power counts E_j A_j: what the scene received, not what missed it.
  std::vector<glm::dvec3> lightIrradiance;
  // false (the effect plan: no reflective surface receives light): only emitting patches
  // shoot, so the solve stops after the direct transport.
  bool interreflection = true;
  // Not 0: rows are made on a worker thread while the solver shoots (solve/rows_in_flight.h),
  // the shooter's row first, the rest of its batch in this many slices, rendering while the
  // first ones shoot. The batches, their seeds, the row cache's contents, order and evictions
  // are those of making each batch at once, so the solution is bitwise the same either way.
  unsigned overlap = 0;
};

enum class StopReason { Converged, MaxShots, Interrupted, NoEnergy };
const char* toString(StopReason r);

struct Solution {
  std::vector<glm::dvec3> B;       // radiosity per element
  std::vector<glm::dvec3> unshot;  // unshot radiosity per element
  int64_t shots = 0;
  uint64_t rowsComputed = 0;
  double unshotFraction = 0.0;
  double emittedPower = 0.0;  // sum over elements and channels of E * A, plus lightPower
  double lightPower = 0.0;    // what the scene received from the lights: sum of E_light A
  StopReason reason = StopReason::Converged;
  double shootSeconds = 0.0;  // CPU time in the shooting updates
  double rowSeconds = 0.0;    // wall time waiting for rows from the source
  double rowMakingSeconds = 0.0;  // wall time the source spent making them (rowSeconds without overlap)
  size_t matrixBytes = 0, matrixPeakBytes = 0;
  uint64_t rowEvictions = 0;
  std::vector<Progress> history;  // one entry per shot
  std::vector<uint32_t> patchShots;  // per patch: how often it shot (they sum to shots)
  // Power that left the scene: shot at no element (sum over the row's factors short of 1).
  double escapedPower = 0.0;
  // "FILE: /surfaces/i: ..." for what the solve found suspicious (an emitter that reaches no
  // receiver, light mostly lost through openings); bake prints them with the scene's.
  std::vector<std::string> warnings;
};

// A radiosity that is not finite or beyond what float outputs hold (3.4e38) is a RuntimeError
// (exit 1) naming the shot, the shooting surface and the receiving one: never "converged".
class ProgressiveSolver {
 public:
  ProgressiveSolver(const Scene& scene, const Geometry& geometry, FormFactorSource& source,
                    SolveOptions options);
  ~ProgressiveSolver();
  // Runs until converged, max shots, or stop.
  Solution solve();

  // Stepwise use (tests check invariants after every shot).
  void begin();
  bool step();  // one shot; false when finished
  const std::vector<glm::dvec3>& radiosity() const { return B_; }
  const std::vector<glm::dvec3>& unshot() const { return unshot_; }
  double unshotFraction() const;
  // Ambient term (Cohen et al. 1988): an estimate of the light not yet shot, spread uniformly,
  // for showing intermediate solutions: B_shown = B + rho * ambient.
  glm::dvec3 ambient() const;
  Solution finish(StopReason reason);
  // begin(), then the state's solution, counts and cached rows in place of the emission.
  void restore(const SolverState& state);
  // The solve part of a state (the caller fills the key); after finish() (which takes in the
  // rows in flight), as it ended.
  SolverState saveState(StopReason reason) const;
  // The same state with the cached rows moved into it instead of copied (tens of MB at the end
  // of a bake's solve); the solver has no rows cached after.
  SolverState takeState(StopReason reason);

 private:
  void addLightShots();
  uint32_t pickShooter() const;
  const SparseRow& rowFor(uint32_t patch, SparseRow& scratch);
  std::vector<ShooterRequest> batchFor(uint32_t patch);
  const SparseRow* rowInFlight(uint32_t patch, bool first);
  void takeInFlight();
  void shoot(uint32_t patch, const SparseRow& row);
  glm::dvec3 nearFieldShots(const SparseRow& row, const glm::dvec3& power);
  SolverState stateWithoutRows(StopReason reason) const;

  const Scene& scene_;
  const Geometry& geo_;
  FormFactorSource& source_;
  SolveOptions opt_;
  RowCache cache_;
  std::vector<glm::dvec3> B_, unshot_;
  // Per element, what the shooting loop reads of a receiver, in one 40-byte record (a row's
  // entries are sparse in element order: one record's line or two instead of three arrays').
  struct Receiver {
    glm::dvec3 rho;
    double area = 0.0;
    uint32_t patch = 0;
  };
  std::vector<Receiver> receiver_;
  std::vector<double> patchUnshotPower_;  // sum over channels of unshot B * A, per patch
  std::vector<glm::dvec3> elementPower_;  // the shooter's elements' unshot power, during a shot
  std::vector<glm::dvec3> nearShot_;      // per near entry of the row (SparseRow::nearAt), during a shot
  std::vector<uint32_t> patchShots_;
  double emitted_ = 0.0;
  double lightReceived_ = 0.0;
  std::vector<uint8_t> emitterPatch_;  // per patch: one of its elements emits
  double meanReflectance_ = 0.0;  // area-weighted, averaged over channels
  int64_t shots_ = 0;
  uint64_t rowRequests_ = 0;
  double shootSeconds_ = 0.0, rowSeconds_ = 0.0;
  double t0_ = 0.0;
  std::vector<Progress> history_;
  double escaped_ = 0.0;
  std::vector<bool> emitterShot_;     // per surface: an emitting patch of it has shot
  std::vector<bool> emitterReaches_;  // per surface: one of its emitting patches' rows sums > 0
  uint64_t rowsBase_ = 0;  // rows computed before a restore
  // The batch in flight (SolveOptions::overlap), not yet in the cache, and the cache lookups of
  // its rows made since it started, replayed in order when it goes in.
  std::unique_ptr<RowsInFlight> inFlight_;
  std::vector<uint32_t> inFlightFinds_;
  double rowMakingSeconds_ = 0.0;
};

}  // namespace rad
