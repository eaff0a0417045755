// Rows in flight (SolveOptions::overlap, solve/rows_in_flight.h): a batch's rows are made on a
// worker thread while the solver shoots the first ones. The batches, their seeds, the row
// cache's evictions and order must be those of making each batch at once, so the solution is
// the same bit for bit: checked here on the CPU with a source whose rows depend on the request
// seed and vary in size (so tight budgets evict, some rows even exceed the budget) and which
// takes a little time per row (so the solver really waits on rows in flight).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "base/error.h"
#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/progressive.h"
#include "solve/solver_state.h"

using namespace rad;

namespace {

// Row of a request: a seed-chosen subset of the elements (3/4 of them on average, so sizes
// vary), each with a seed-drawn factor, the whole scaled to sum to 0.9.
class SeededSource final : public FormFactorSource {
 public:
  explicit SeededSource(const Geometry& g, int failAtCall = -1) : g_(g), failAt_(failAtCall) {}
  std::string name() const override { return "seeded"; }
  size_t preferredBatch() const override { return 8; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override {
    if (calls_++ == failAt_) throw RuntimeError("injected source failure");
    for (size_t s = 0; s < shooters.size(); ++s) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      uint64_t z = shooters[s].seed * 0x9E3779B97F4A7C15ull + shooters[s].patch;
      auto next = [&] { return (z = z * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
      SparseRow& row = rows[s];
      row.element.clear(), row.factor.clear();
      double sum = 0.0;
      for (uint32_t e = 0; e < g_.elements.size(); ++e)
        if (next() % 4 != 0) row.element.push_back(e), row.factor.push_back(float(1 + next() % 100)), sum += row.factor.back();
      for (float& f : row.factor) f = float(0.9 * f / sum);
      ++rows_;
    }
  }
  uint64_t rowsComputed() const override { return rows_; }

 private:
  const Geometry& g_;
  int failAt_;
  int calls_ = 0;
  uint64_t rows_ = 0;
};

std::string room() {
  return R"({"materials": {"lit": {"reflectance": [0.5, 0.6, 0.7], "emission": [1, 2, 3]},
                         "m": {"reflectance": [0.7, 0.6, 0.5]}},
    "surfaces": [
      {"name": "bottom", "material": "lit", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]},
      {"name": "top", "material": "m", "polygon": [[0,1,0],[1,1,0],[1,1,1],[0,1,1]]},
      {"name": "front", "material": "m", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
      {"name": "back", "material": "m", "polygon": [[0,0,1],[0,1,1],[1,1,1],[1,0,1]]}],
    "solver": {"patch_size": 0.25, "element_size": 0.125, "tolerance": 0.001}})";
}

struct Solved {
  Solution solution;
  SolverState state;
};

Solved solveWith(const Scene& scene, const Geometry& g, size_t budget, unsigned overlap) {
  SeededSource source(g);
  SolveOptions o;
  o.tolerance = 1e-3;
  o.budgetBytes = budget;
  o.overlap = overlap;
  ProgressiveSolver solver(scene, g, source, o);
  Solved r;
  r.solution = solver.solve();
  r.state = solver.saveState(r.solution.reason);
  return r;
}

bool sameBits(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::dvec3)) == 0;
}

TEST(Overlap, RowsInFlightGiveTheSameSolutionEvictionsAndCacheBitForBit) {
  const Scene scene = parseScene(room(), "room.json");
  const Geometry g = buildGeometry(scene);
  const size_t rowBytes = g.elements.size() * 8;  // about the largest row's bytes
  // Roomy (no eviction), a few rows, fewer than a batch, and less than some single rows.
  // Slices of 1 to 7 rows (a batch of 8 is the shooter and 7 more).
  const unsigned slices[] = {1, 2, 7, 4};
  const size_t budgets[] = {size_t(1) << 30, 20 * rowBytes, 5 * rowBytes, rowBytes * 4 / 5};
  for (size_t k = 0; k < 4; ++k) {
    const size_t budget = budgets[k];
    SCOPED_TRACE("budget " + std::to_string(budget) + ", slices " + std::to_string(slices[k]));
    const Solved off = solveWith(scene, g, budget, 0), on = solveWith(scene, g, budget, slices[k]);
    EXPECT_TRUE(sameBits(off.solution.B, on.solution.B));
    EXPECT_TRUE(sameBits(off.solution.unshot, on.solution.unshot));
    EXPECT_EQ(off.solution.shots, on.solution.shots);
    EXPECT_EQ(off.solution.rowsComputed, on.solution.rowsComputed);
    EXPECT_EQ(off.solution.rowEvictions, on.solution.rowEvictions);
    EXPECT_EQ(off.solution.matrixBytes, on.solution.matrixBytes);
    EXPECT_EQ(off.solution.matrixPeakBytes, on.solution.matrixPeakBytes);
    EXPECT_EQ(off.solution.patchShots, on.solution.patchShots);
    EXPECT_EQ(off.state.rowRequests, on.state.rowRequests);
    ASSERT_EQ(off.state.rows.size(), on.state.rows.size()) << "the same rows cached";
    for (size_t k = 0; k < off.state.rows.size(); ++k) EXPECT_EQ(off.state.rows[k].first, on.state.rows[k].first) << "LRU order";
    if (budget < 30 * rowBytes && budget > rowBytes) EXPECT_GT(off.solution.rowEvictions, 0u) << "meant to evict";
    if (budget < 30 * rowBytes) EXPECT_GT(off.solution.rowsComputed, g.patches.size()) << "some rows made twice";
    EXPECT_GE(on.solution.rowMakingSeconds, 0.0);
  }
}

TEST(Overlap, ASourceFailingOnTheWorkerFailsTheSolveWithItsError) {
  const Scene scene = parseScene(room(), "room.json");
  const Geometry g = buildGeometry(scene);
  SeededSource source(g, 3);  // the fourth slice: a batch already in flight, some of it shot
  SolveOptions o;
  o.overlap = 4;
  ProgressiveSolver solver(scene, g, source, o);
  try {
    solver.solve();
    FAIL() << "expected the source's error";
  } catch (const RuntimeError& e) {
    EXPECT_STREQ(e.what(), "injected source failure");
  }
}

}  // namespace
