// Numerical hard cases on the CPU: the progressive solver with form-factor sources whose
// answers are known (no device needed), the memory refusal of absurd meshes, and the
// degenerate-geometry diagnostics. Each test states the physics it checks and its tolerance.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/light_irradiance.h"
#include "mesh/diagnostics.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "solve/progressive.h"
#include "scene/scene.h"

using namespace rad;

namespace {

// The interior of a sphere: every element sees every element (itself included) with
// F = A_j / A_total (Siegel & Howell). Rows sum to 1 and reciprocity A_i F_ij = A_j F_ji holds
// exactly, so the solver's bookkeeping is all that is tested. The geometry is only bookkeeping.
class SphereSource final : public FormFactorSource {
 public:
  explicit SphereSource(const Geometry& g) : g_(g) {}
  std::string name() const override { return "sphere"; }
  size_t preferredBatch() const override { return 8; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override {
    for (size_t s = 0; s < shooters.size(); ++s) {
      rows[s].element.resize(g_.elements.size());
      rows[s].factor.resize(g_.elements.size());
      for (uint32_t e = 0; e < g_.elements.size(); ++e) {
        rows[s].element[e] = e;
        rows[s].factor[e] = float(g_.elements[e].area / g_.totalArea);
      }
      ++rows_;
    }
  }
  uint64_t rowsComputed() const override { return rows_; }

 private:
  const Geometry& g_;
  uint64_t rows_ = 0;
};

// Differential area at x (normal n) to a polygon, exactly (Lambert's contour formula):
// F = 1/(2 pi) sum_k beta_k n . unit(r_k x r_k+1). Only for a polygon wholly in front of x that
// faces x; in a convex closed room nothing occludes, so every row sums to 1.
double pointToPolygon(const glm::dvec3& x, const glm::dvec3& n, const std::vector<glm::dvec3>& poly) {
  double sum = 0.0;
  for (size_t k = 0; k < poly.size(); ++k) {
    glm::dvec3 a = poly[k] - x, b = poly[(k + 1) % poly.size()] - x;
    glm::dvec3 c = glm::cross(a, b);
    double len = glm::length(c);
    if (len <= 0.0) continue;
    double beta = std::atan2(len, glm::dot(a, b));
    sum += beta * glm::dot(n, c / len);
  }
  return std::abs(sum) / (2.0 * std::numbers::pi);
}

// Patch centroid -> element polygon, for convex rooms (nothing occludes).
class AnalyticSource final : public FormFactorSource {
 public:
  explicit AnalyticSource(const Geometry& g) : g_(g) {}
  std::string name() const override { return "analytic"; }
  size_t preferredBatch() const override { return 4; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override {
    for (size_t s = 0; s < shooters.size(); ++s) {
      const Patch& p = g_.patches[shooters[s].patch];
      SparseRow& row = rows[s];
      row.element.clear();
      row.factor.clear();
      for (uint32_t e = 0; e < g_.elements.size(); ++e) {
        const Element& el = g_.elements[e];
        double size = std::sqrt(el.area);
        if (glm::dot(el.normal, p.centroid - el.centroid) <= 1e-9 * size) continue;  // edge-on or facing away
        if (glm::dot(p.normal, el.centroid - p.centroid) <= 1e-9 * size) continue;   // behind the shooter
        std::vector<glm::dvec3> poly;
        for (uint32_t k = 0; k < el.vertexCount; ++k) poly.push_back(g_.vertices[el.vertex[k]]);
        double f = pointToPolygon(p.centroid, p.normal, poly);
        if (f > 0) {
          row.element.push_back(e);
          row.factor.push_back(float(f));
        }
      }
      ++rows_;
    }
  }
  uint64_t rowsComputed() const override { return rows_; }

 private:
  const Geometry& g_;
  uint64_t rows_ = 0;
};

// A closed unit box, every face of material "m" (reflectance rho, emission E on the floor
// only unless allEmit), with the given patch and element sizes.
std::string closedBox(double rho, bool allEmit, double patch = 0.25, double element = 0.125) {
  auto face = [](const char* name, const char* mat, const char* poly) {
    return std::string(R"({"name": ")") + name + R"(", "material": ")" + mat + R"(", "polygon": )" + poly + "}";
  };
  const char* floorMat = "lit";
  const char* other = allEmit ? "lit" : "m";
  std::ostringstream s;
  s << R"({"materials": {"lit": {"reflectance": [)" << rho << "," << rho << "," << rho
    << R"(], "emission": [1, 2, 3]}, "m": {"reflectance": [)" << rho << "," << rho << "," << rho << R"(]}},
    "surfaces": [)"
    << face("bottom", floorMat, "[[0,0,0],[0,0,1],[1,0,1],[1,0,0]]") << ","
    << face("top", other, "[[0,1,0],[1,1,0],[1,1,1],[0,1,1]]") << ","
    << face("front", other, "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]") << ","
    << face("back", other, "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]") << ","
    << face("left", other, "[[0,0,0],[0,1,0],[0,1,1],[0,0,1]]") << ","
    << face("right", other, "[[1,0,0],[1,0,1],[1,1,1],[1,1,0]]") << R"(],
    "solver": {"patch_size": )"
    << patch << R"(, "element_size": )" << element << R"(, "tolerance": 0.001}})";
  return s.str();
}

struct Energy {
  double worst = 0.0;  // largest |lhs - rhs| / rhs over shots and channels
  int64_t shots = 0;
};

// sum(A B) + rho/(1-rho) sum(A dB_unshot) = sum(A E)/(1-rho), per channel, after every shot.
// Each shot of power P moves rho P (row sum 1) into B and changes the unshot power by
// -(1 - rho) P, so the left side is constant; it equals the right side before the first shot.
// It needs rows that sum to 1 (a closed scene) and uniform rho; not reciprocity, which the
// converged B's distribution needs.
Energy checkEnergyEveryShot(ProgressiveSolver& solver, const Geometry& g, double rho, glm::dvec3 emittedPower) {
  Energy out;
  solver.begin();
  while (solver.step()) {
    ++out.shots;
    glm::dvec3 lhs(0.0);
    for (size_t i = 0; i < g.elements.size(); ++i)
      lhs += g.elements[i].area * (solver.radiosity()[i] + rho / (1 - rho) * solver.unshot()[i]);
    glm::dvec3 rhs = emittedPower / (1 - rho);
    for (int c = 0; c < 3; ++c) out.worst = std::max(out.worst, std::abs(lhs[c] - rhs[c]) / rhs[c]);
  }
  return out;
}

glm::dvec3 emitted(const Scene& s, const Geometry& g) {
  glm::dvec3 p(0.0);
  for (const Element& e : g.elements) p += e.area * s.materials[e.material].emission;
  return p;
}

}  // namespace

TEST(HardCases, PointLightInAClosedBoxConvergesWithTheEnergyInvariant) {
  // A dark closed box (rho 0.9, no emitter) lit only by a point light of 3 W per channel
  // inside: the walls receive all of it (sum E_j A_j = 3 W within 1%: the lights' first shot
  // loses nothing in a closed room), the invariant holds after every shot with the lights' shot
  // as the start (sum A E_light rho / (1 - rho) on the right), within 1e-3, and the solve
  // converges to sum A B = rho P / (1 - rho) (every bounce kept, rows summing to 1).
  nlohmann::json doc = nlohmann::json::parse(closedBox(0.9, false));
  doc["materials"]["lit"]["emission"] = {0, 0, 0};
  doc["lights"] = {{{"type", "point"}, {"position", {0.3, 0.6, 0.4}}, {"power", {3, 3, 3}}}};
  Scene scene = parseScene(doc.dump(), "box.json");
  Geometry g = buildGeometry(scene);
  EmbreeScene embree(g);
  SolveOptions so;
  so.tolerance = 1e-4;
  so.lightIrradiance = LightIrradiance(scene, g, embree).perElement();
  glm::dvec3 received(0.0);
  for (size_t i = 0; i < g.elements.size(); ++i) received += so.lightIrradiance[i] * g.elements[i].area;
  EXPECT_NEAR(received.x, 3.0, 0.03);
  AnalyticSource src(g);
  ProgressiveSolver solver(scene, g, src, so);
  Energy e = checkEnergyEveryShot(solver, g, 0.9, 0.9 * received);
  std::printf("point light in a closed box: received %.4f W of 3, %lld shots, worst energy-invariant error %.2e\n",
              received.x, (long long)e.shots, e.worst);
  EXPECT_LT(e.worst, 1e-3);
  Solution sol = solver.finish(StopReason::Converged);
  EXPECT_LT(sol.unshotFraction, 1e-4);
  EXPECT_NEAR(sol.lightPower, 3.0 * received.x, 1e-9);
  double sumAB = 0.0;
  for (size_t i = 0; i < g.elements.size(); ++i) sumAB += sol.B[i].x * g.elements[i].area;
  EXPECT_NEAR(sumAB, 0.9 * received.x / 0.1, 0.01 * 0.9 * received.x / 0.1);
}

TEST(HardCases, EnergyInvariantHoldsAfterEveryShotInAClosedBox) {
  // Exact rows (sphere interior) at rho 0.5 and 0.99, and analytic point-to-polygon rows of a
  // real box at rho 0.9 (rows sum to 1 within float rounding): the invariant within 1e-3
  // relative after every shot (it is met within about 1e-6; float factors are the limit).
  for (double rho : {0.5, 0.99}) {
    Scene scene = parseScene(closedBox(rho, false), "box.json");
    Geometry g = buildGeometry(scene);
    SphereSource src(g);
    SolveOptions so;
    so.tolerance = 1e-3;
    ProgressiveSolver solver(scene, g, src, so);
    Energy e = checkEnergyEveryShot(solver, g, rho, emitted(scene, g));
    std::printf("sphere rows, rho %.2f: %lld shots, worst energy-invariant error %.2e\n", rho, (long long)e.shots,
                e.worst);
    EXPECT_LT(e.worst, 1e-3);
    EXPECT_GT(e.shots, 0);
  }
  Scene scene = parseScene(closedBox(0.9, false), "box.json");
  Geometry g = buildGeometry(scene);
  AnalyticSource src(g);
  SolveOptions so;
  so.tolerance = 1e-3;
  ProgressiveSolver solver(scene, g, src, so);
  Energy e = checkEnergyEveryShot(solver, g, 0.9, emitted(scene, g));
  std::printf("analytic rows, rho 0.90: %lld shots, worst energy-invariant error %.2e\n", (long long)e.shots, e.worst);
  EXPECT_LT(e.worst, 1e-3);
}

TEST(HardCases, AnalyticRowsSumToOneAndAreReciprocalToSecondOrder) {
  // Inside a convex closed box the point-to-polygon factors of each row sum to 1 (within 1e-5:
  // float entries). Reciprocity A_i F_ij = A_j F_ji holds only as the patches shrink: a
  // patch's centroid stands for the whole patch, a midpoint rule whose relative error is of
  // order (patch diameter / distance)^2. Checked: the error of every pair is below that bound.
  Scene scene = parseScene(closedBox(0.5, false, 0.125, 0.125), "box.json");
  Geometry g = buildGeometry(scene);
  AnalyticSource src(g);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < g.patches.size(); ++p) req.push_back({p, p});
  std::vector<SparseRow> rows(req.size());
  src.computeRows(req, rows);
  double worstSum = 0.0;
  for (const SparseRow& r : rows) worstSum = std::max(worstSum, std::abs(r.sum() - 1.0));
  // Patch-to-patch factors (one element per patch here).
  const size_t P = g.patches.size();
  std::vector<double> F(P * P, 0.0);
  for (size_t i = 0; i < P; ++i)
    for (size_t k = 0; k < rows[i].element.size(); ++k) F[i * P + g.elements[rows[i].element[k]].patch] += rows[i].factor[k];
  const double diameter = 0.125 * std::sqrt(2.0);
  double worstRatio = 0.0, worstFar = 0.0;
  for (size_t i = 0; i < P; ++i)
    for (size_t j = i + 1; j < P; ++j) {
      double a = g.patches[i].area * F[i * P + j], b = g.patches[j].area * F[j * P + i];
      if (a + b <= 0) continue;
      double err = std::abs(a - b) / (0.5 * (a + b));
      double d = glm::distance(g.patches[i].centroid, g.patches[j].centroid);
      double bound = (diameter / d) * (diameter / d);
      worstRatio = std::max(worstRatio, err / bound);
      if (d > 4 * diameter) worstFar = std::max(worstFar, err);
    }
  std::printf("analytic rows: worst |row sum - 1| %.2e; reciprocity error at most %.2f x (diameter/distance)^2, "
              "%.2f%% beyond 4 diameters\n",
              worstSum, worstRatio, 100 * worstFar);
  EXPECT_LT(worstSum, 1e-5);
  EXPECT_LT(worstRatio, 1.0);
}

TEST(HardCases, ReflectanceNearOneConvergesToTheFurnaceAnswer) {
  // Every face emits E = (1, 2, 3) with rho = 0.99 inside a sphere-like enclosure: B = E/(1-rho)
  // = 100 E. Each shot keeps rho of the power in play, so convergence takes ~1/(1-rho) times
  // longer but nothing grows without bound. At the stop, by the energy invariant, mean B =
  // E/(1-rho) (1 - rho u) for an unshot fraction u < 1e-3: within 1e-3 relative, and every
  // element equal to the mean within 1e-3 (the enclosure is uniform).
  const double rho = 0.99;
  Scene scene = parseScene(closedBox(rho, true), "box.json");
  Geometry g = buildGeometry(scene);
  SphereSource src(g);
  SolveOptions so;
  so.tolerance = 1e-3;
  Solution sol = ProgressiveSolver(scene, g, src, so).solve();
  EXPECT_EQ(sol.reason, StopReason::Converged);
  for (int c = 0; c < 3; ++c) {
    double E = c + 1.0, furnace = E / (1 - rho);
    double lo = 1e300, hi = -1e300, mean = 0.0;
    for (size_t i = 0; i < g.elements.size(); ++i) {
      ASSERT_TRUE(std::isfinite(sol.B[i][c]));
      lo = std::min(lo, sol.B[i][c]);
      hi = std::max(hi, sol.B[i][c]);
      mean += sol.B[i][c] * g.elements[i].area / g.totalArea;
    }
    EXPECT_NEAR(mean, furnace, 1e-3 * furnace) << "channel " << c;
    EXPECT_LT((hi - lo) / mean, 1e-3) << "channel " << c;
    if (c == 0)
      std::printf("rho 0.99: %lld shots, mean B %.4f (furnace %.1f, %+.2e), spread %.2e, unshot %.2e\n",
                  (long long)sol.shots, mean, furnace, mean / furnace - 1, (hi - lo) / mean, sol.unshotFraction);
  }
}

TEST(HardCases, ReflectanceVeryNearOneStopsCleanlyAtMaxShots) {
  // rho = 0.999 with max_shots 3000: far from converged (it would need ~1000x the shots of
  // rho = 0), the solver stops at the cap with reason max_shots, finite B below the furnace
  // answer E/(1-rho), and the energy invariant intact (1e-3).
  const double rho = 0.999;
  Scene scene = parseScene(closedBox(rho, true), "box.json");
  Geometry g = buildGeometry(scene);
  SphereSource src(g);
  SolveOptions so;
  so.tolerance = 1e-6;
  so.maxShots = 3000;
  ProgressiveSolver solver(scene, g, src, so);
  Energy e = checkEnergyEveryShot(solver, g, rho, emitted(scene, g));
  Solution sol = solver.finish(StopReason::MaxShots);
  EXPECT_EQ(e.shots, 3000);
  EXPECT_LT(e.worst, 1e-3);
  EXPECT_GT(sol.unshotFraction, 1e-3);
  for (const glm::dvec3& b : sol.B)
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(b[c]));
      EXPECT_LE(b[c], (c + 1.0) / (1 - rho) * (1 + 1e-6));
    }
  std::printf("rho 0.999: stopped after %lld shots, unshot fraction %.3f, energy error %.2e\n", (long long)e.shots,
              sol.unshotFraction, e.worst);
}

TEST(HardCases, EmitterFacingAwayFromEverythingLightsNothing) {
  // The emitter faces +y, away from the floor below it: its row is empty (the exact source
  // gives 0 for a receiver behind the shooter), it shoots once, and the floor stays at 0.
  Scene scene = parseScene(R"({"materials": {"e": {"reflectance": [0.5,0.5,0.5], "emission": [10,10,10]},
      "g": {"reflectance": [0.5,0.5,0.5]}},
    "surfaces": [{"name": "lamp", "material": "e", "polygon": [[0,1,0],[0,1,1],[1,1,1],[1,1,0]]},
                 {"name": "floor", "material": "g", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]}],
    "solver": {"patch_size": 0.5, "element_size": 0.25}})",
                           "away.json");
  Geometry g = buildGeometry(scene);
  AnalyticSource src(g);
  Solution sol = ProgressiveSolver(scene, g, src, SolveOptions{}).solve();
  EXPECT_EQ(sol.reason, StopReason::Converged);
  for (size_t i = 0; i < g.elements.size(); ++i)
    if (scene.surfaces[g.elements[i].surface].name == "floor") {
      EXPECT_EQ(sol.B[i], glm::dvec3(0.0));
    }
  EXPECT_EQ(sol.unshotFraction, 0.0);
}

TEST(HardCases, ASceneWithoutEmittersHasNoEnergyToShoot) {
  Scene scene = parseScene(closedBox(0.5, false), "dark.json", {{"materials.lit.emission", {0, 0, 0}}});
  Geometry g = buildGeometry(scene);
  SphereSource src(g);
  Solution sol = ProgressiveSolver(scene, g, src, SolveOptions{}).solve();
  EXPECT_EQ(sol.reason, StopReason::NoEnergy);
  EXPECT_EQ(sol.shots, 0);
}

// ---- Refusing meshes that would not fit ------------------------------------------------------

TEST(ElementBudget, AbsurdElementSizesAreRefusedFromTheCountsWithTheCount) {
  // A unit square at element size 1e-6 is 10^12 elements: refused before any allocation (the
  // check takes microseconds), naming the path, the count and the memory it would need.
  Scene scene = parseScene(closedBox(0.5, false), "box.json", {{"solver.element_size", 1e-6}});
  double n = estimateElementCount(scene);
  EXPECT_DOUBLE_EQ(n, 6e12);
  MemoryLimits limits{uint64_t(16) << 30, 0, 0};
  auto t0 = std::chrono::steady_clock::now();
  try {
    checkElementBudget(scene, n, limits);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_TRUE(m.starts_with("box.json: /solver/element_size: element size 1e-06 would make 6000000000000 elements"))
        << m;
    EXPECT_NE(m.find("use a larger element_size"), std::string::npos) << m;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.1);
  // An element size that underflows: counted as infinite, still refused with a message.
  Scene tiny = parseScene(closedBox(0.5, false), "box.json", {{"solver.element_size", 1e-300}});
  EXPECT_THROW(checkElementBudget(tiny, estimateElementCount(tiny), limits), InputError);
}

TEST(ElementBudget, TheLimitFollowsHostAndDeviceMemoryAndTheBufferRange) {
  MemoryLimits l;
  EXPECT_EQ(maxElements(l), kMaxElementIds);
  l.hostBytes = uint64_t(1) << 30;  // 1 GiB host: 1M elements at 1024 bytes
  EXPECT_EQ(maxElements(l), (uint64_t(1) << 30) / kHostBytesPerElement);
  l.deviceBufferRange = uint64_t(1) << 20;  // one row of 8-byte entries: 131072 elements
  EXPECT_EQ(maxElements(l), 131072u);
  l.deviceBytes = kDeviceBytesPerElement * 1000;
  EXPECT_EQ(maxElements(l), 1000u);
  // The message names the limit that binds.
  Scene scene = parseScene(closedBox(0.5, false), "box.json");
  MemoryLimits device{uint64_t(64) << 30, uint64_t(64) << 30, 1 << 20};
  try {
    checkElementBudget(scene, 200000, device);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the device's largest storage buffer"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(checkElementBudget(scene, 1000, device));
}

// The least a hemicube bake allocates (one shooter's 5 x R^2 item and depth texels, 8 bytes,
// and 208 bytes per element): a heap one byte short of it refuses the scene at
// /solver/hemicube_resolution naming both parts; a heap that holds it exactly passes.
TEST(ElementBudget, AHemicubeWhoseMinimumBuffersExceedTheDeviceHeapIsRefused) {
  Scene scene = parseScene(closedBox(0.5, false), "box.json", {{"solver.hemicube_resolution", 4096}});
  const double elements = estimateElementCount(scene);
  const uint64_t need = minimumHemicubeDeviceBytes(4096, elements);
  EXPECT_EQ(need, uint64_t(5) * 4096 * 4096 * 8 + uint64_t(elements) * kDeviceBytesPerElement);
  EXPECT_NO_THROW(checkHemicubeMinimum(scene, elements, need));
  EXPECT_NO_THROW(checkHemicubeMinimum(scene, elements, 0));  // heap not known
  try {
    checkHemicubeMinimum(scene, elements, need - 1);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.starts_with("box.json: /solver/hemicube_resolution: one shooter's item and depth images at R = 4096 "
                              "(640 MiB)"))
        << m;
    EXPECT_NE(m.find("use a smaller hemicube_resolution"), std::string::npos) << m;
  }
}

TEST(FuzzRegression, AnElementSizeThatOverflowsTheMeshersCountsIsRefusedBeforeCounting) {
  // Found by tests/fuzz (tests/fuzz/corpus/regress_countmesh_overflow.json): element_size
  // 0.51e-300 makes countMesh convert ~1e300 cells to int (undefined behaviour, geometry.cpp).
  // The bake checks the overflow-safe estimate first and refuses it with an input error.
  const char* text = R"({"materials":{"w":{"reflectance":[0.5,0.5,0.5],"emission":[1,1,1]}},"surfaces":[
    {"name":"room","material":"w","box":{"size":[5,3,4],"inward":true}},
    {"name":"ball","material":"w","sphere":{"radius":0.5,"segments":[8,4]},"transform":{"translate":[0,1,0]}},
    {"name":"ring","material":"w","torus":{"major_radius":4,"minor_radius":0.2,"segments":[8,4]},
     "transform":{"rotate":{"axis":[1,0,0],"deg":30},"scale":0.5}},
    {"name":"wall","material":"w","polygon":[[0,0,0],[1,0,0],[1,1,0],[0,1,0]],"two_sided":true}],
    "solver":{"patch_size":2,"element_size":0.51e-300,"crease_angle_deg":30}})";
  Scene scene = parseScene(text, "fuzz.json");
  double n = estimateElementCount(scene);
  EXPECT_GT(n, 1e300);
  try {
    checkElementBudget(scene, n, MemoryLimits{uint64_t(16) << 30, 0, 0});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("fuzz.json: /solver/element_size: element size 5.1e-301 would make"))
        << e.what();
  }
}

TEST(ElementBudget, EstimateMatchesTheMesherOnOrdinaryScenes) {
  for (const char* json : {"box", "tri"}) {
    std::string text = std::string(json) == "box"
                           ? closedBox(0.5, false, 0.3, 0.07)
                           : R"({"materials": {"m": {"reflectance": [0.5,0.5,0.5]}}, "surfaces": [
                                {"name": "p", "material": "m", "polygon": [[0,0,0],[1,0,0],[1.3,0.6,0],[0.5,1.1,0],[-0.2,0.5,0]]}],
                                "solver": {"patch_size": 0.21, "element_size": 0.05}})";
    Scene scene = parseScene(text, "x.json");
    EXPECT_EQ(estimateElementCount(scene), double(countMesh(scene).elements)) << json;
    EXPECT_EQ(estimateElementCount(scene), double(buildGeometry(scene).elements.size())) << json;
  }
}

// ---- Degenerate geometry -----------------------------------------------------------------

namespace {
std::string twoSquares(const char* second) {
  return std::string(R"({"materials": {"m": {"reflectance": [0.5,0.5,0.5], "emission": [1,1,1]}},
    "surfaces": [{"name": "a", "material": "m", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
                 {"name": "b", "material": "m", "polygon": )") +
         second + "}]}";
}
size_t countWith(const std::vector<std::string>& w, const std::string& what) {
  size_t n = 0;
  for (const auto& s : w) n += s.find(what) != std::string::npos;
  return n;
}
}  // namespace

TEST(Diagnostics, DuplicateAndCoplanarOverlappingPolygonsAreWarnedWithTheirPaths) {
  auto dup = sceneWarnings(parseScene(twoSquares("[[1,0,0],[1,1,0],[0,1,0],[0,0,0]]"), "x.json"));
  ASSERT_EQ(dup.size(), 1u);
  EXPECT_TRUE(dup[0].starts_with("x.json: /surfaces/1: surface 'b' duplicates /surfaces/0 (surface 'a')")) << dup[0];
  auto over = sceneWarnings(parseScene(twoSquares("[[0.5,0.5,0],[1.5,0.5,0],[1.5,1.5,0],[0.5,1.5,0]]"), "x.json"));
  ASSERT_EQ(over.size(), 1u);
  EXPECT_NE(over[0].find("overlaps /surfaces/0 (surface 'a') in the same plane"), std::string::npos) << over[0];
  EXPECT_NE(over[0].find("25% of the smaller"), std::string::npos) << over[0];
  // Back to back (a two-sided wall), side by side (sharing an edge), parallel planes apart:
  // nothing to say.
  for (const char* fine : {"[[0,0,0],[0,1,0],[1,1,0],[1,0,0]]", "[[1,0,0],[2,0,0],[2,1,0],[1,1,0]]",
                           "[[0,0,0.001],[1,0,0.001],[1,1,0.001],[0,1,0.001]]"})
    EXPECT_TRUE(sceneWarnings(parseScene(twoSquares(fine), "x.json")).empty()) << fine;
}

TEST(Diagnostics, SliversAndZeroAreaFanTrianglesAreWarned) {
  // A pentagon with a collinear vertex on its left edge: its last fan triangle (0, 3, 4) has
  // zero area. A needle triangle: a sliver. Neither is an input error.
  auto w = sceneWarnings(parseScene(
      twoSquares("[[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0.5,1]]}, {\"name\": \"c\", \"material\": \"m\", "
                 "\"polygon\": [[0,0,2],[1,0,2],[0.5,0.0001,2]]"),
      "x.json"));
  EXPECT_EQ(countWith(w, "/surfaces/1: surface 'b': its fan triangle (0, 3, 4) has zero area"), 1u)
      << ::testing::PrintToString(w);
  EXPECT_EQ(countWith(w, "/surfaces/2: surface 'c': its fan triangle (0, 1, 2) is a sliver"), 1u)
      << ::testing::PrintToString(w);
  // Meshing it gives zero-area elements, finite everywhere.
  Scene s = parseScene(twoSquares("[[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0.5,1]]"), "x.json");
  Geometry g = buildGeometry(s);
  size_t zero = 0;
  for (const Element& e : g.elements) {
    zero += e.area == 0.0;
    EXPECT_TRUE(std::isfinite(e.area) && std::isfinite(e.centroid.x));
  }
  EXPECT_GT(zero, 0u);
}

TEST(Diagnostics, ALargePlanarMeshIsCheckedQuicklyWithoutFalseAlarms) {
  // 20000 triangles tiling one plane (sharing edges, never overlapping) in well under a second.
  std::ostringstream s;
  s << R"({"materials": {"m": {"reflectance": [0.5,0.5,0.5]}}, "surfaces": [)";
  const int n = 100;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s << (i || j ? "," : "") << R"({"name": "t", "material": "m", "polygon": [[)" << i << "," << j << ",0],["
        << i + 1 << "," << j << ",0],[" << i + 1 << "," << j + 1 << R"(,0]]},)";
      s << R"({"name": "t", "material": "m", "polygon": [[)" << i << "," << j << ",0],[" << i + 1 << "," << j + 1
        << ",0],[" << i << "," << j + 1 << ",0]]}";
    }
  s << "]}";
  Scene scene = parseScene(s.str(), "mesh.json");
  auto t0 = std::chrono::steady_clock::now();
  auto w = sceneWarnings(scene);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("20000 coplanar triangles: %zu warnings in %.3f s\n", w.size(), seconds);
  EXPECT_TRUE(w.empty()) << w[0];
  EXPECT_LT(seconds, 1.0);
}

TEST(Diagnostics, CoordinatesBeyondFloatRangeAreInputErrors) {
  Scene ok = parseScene(twoSquares("[[0,0,1],[1,0,1],[1,1,1],[0,1,1]]"), "x.json");
  EXPECT_NO_THROW(checkRepresentable(ok));
  Scene far = parseScene(twoSquares("[[0,0,1e31],[1e31,0,1e31],[1e31,1e31,1e31],[0,1e31,1e31]]"), "x.json");
  try {
    checkRepresentable(far);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("x.json: /surfaces/1/polygon/0/2: expected a coordinate within"))
        << e.what();
  }
}
