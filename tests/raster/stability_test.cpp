// Hard cases on the device (lavapipe in CI): scale invariance, light leaks at contacts and
// shared walls, reflectance near 1, degenerate and tiny-beside-huge geometry, invariants of
// the rows of every test scene, submission splitting, and what deterministic accumulation
// costs. Each test states the physics it checks and its tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <set>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "context.h"
#include "mesh/diagnostics.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "formfactor/hemicube.h"
#include "hemicube_source.h"
#include "solve/progressive.h"
#include "scene/scene.h"

#include "test_support.h"
#include "raster/raster_device.h"

using namespace rad;
namespace fs = std::filesystem;

namespace {

using testing_support::scenePath;


HemicubeOptions optionsFor(const Scene& s) {
  HemicubeOptions ho;
  ho.resolution = uint32_t(s.solver.hemicube_resolution);
  ho.floatAccumulate = s.solver.accumulation == "device_float";
  ho.samples = uint32_t(s.solver.hemicube_samples);
  return ho;
}

struct Baked {
  Scene scene;
  Geometry geo;
  Solution sol;
};

Baked bake(Scene scene) {
  Baked b{std::move(scene), {}, {}};
  b.geo = buildGeometry(b.scene);
  HemicubeSource source(device(), b.geo, optionsFor(b.scene));
  SolveOptions so = testing_support::solveOptions(b.scene);
  b.sol = ProgressiveSolver(b.scene, b.geo, source, so).solve();
  return b;
}
Baked bake(const std::string& file, std::vector<Override> overrides = {}) {
  return bake(loadScene(scenePath(file), overrides));
}

// Area-weighted mean radiosity (channel 0) of the surfaces whose name starts with `prefix`.
double meanB(const Baked& b, const std::string& prefix, double* maxB = nullptr) {
  double sum = 0.0, area = 0.0, hi = 0.0;
  for (size_t i = 0; i < b.geo.elements.size(); ++i) {
    const Element& e = b.geo.elements[i];
    if (!b.scene.surfaces[e.surface].name.starts_with(prefix)) continue;
    sum += e.area * b.sol.B[i].x;
    area += e.area;
    hi = std::max(hi, b.sol.B[i].x);
  }
  if (maxB) *maxB = hi;
  return area > 0 ? sum / area : 0.0;
}

bool allFinite(const Baked& b) {
  for (const auto& v : b.sol.B)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(v[c]) || v[c] < 0) return false;
  return true;
}

// The scene JSON with every coordinate and length scaled by s.
Scene scaled(const std::string& file, double s) {
  std::ifstream in(scenePath(file));
  nlohmann::json j = nlohmann::json::parse(in);
  for (auto& surface : j["surfaces"])
    for (auto& v : surface["polygon"])
      for (auto& x : v) x = x.get<double>() * s;
  for (const char* k : {"patch_size", "element_size"})
    if (j["solver"].contains(k)) j["solver"][k] = j["solver"][k].get<double>() * s;
  j.erase("camera");
  return parseScene(j.dump(), file + " x" + std::to_string(s));
}

}  // namespace

// ---- Submissions --------------------------------------------------------------------------

TEST(Submissions, SplittingFollowsTheMeasuredTimePerHemicube) {
  EXPECT_EQ(hemicubesPerSubmission(32, 0.0, 0.25), 2u);     // nothing measured: a probe of 2
  EXPECT_EQ(hemicubesPerSubmission(1, 0.0, 0.25), 1u);
  EXPECT_EQ(hemicubesPerSubmission(32, 0.001, 0.25), 32u);  // 250 would fit: the batch
  EXPECT_EQ(hemicubesPerSubmission(32, 0.02, 0.25), 12u);   // 12 x 20 ms = 240 ms
  EXPECT_EQ(hemicubesPerSubmission(32, 0.5, 0.25), 1u);     // one alone is over: cannot split
  EXPECT_EQ(hemicubesPerSubmission(0, 0.01, 0.25), 1u);
  EXPECT_EQ(hemicubesPerSubmission(32, std::nan(""), 0.25), 2u);
}

TEST(Submissions, BatchesAreSplitWithoutChangingARow) {
  // The same 24 hemicubes in as few submissions as the batch allows, and one per submission
  // (a 1 microsecond target): rows bitwise equal, since each row depends only on its frame.
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 40}});
  Geometry geo = buildGeometry(scene);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < 24; ++p) req.push_back({p * 5 % uint32_t(geo.patches.size()), 77 + p});
  std::vector<std::vector<SparseRow>> rows(2, std::vector<SparseRow>(req.size()));
  uint64_t submissions[2];
  double longest[2];
  for (int k = 0; k < 2; ++k) {
    HemicubeOptions ho;
    ho.resolution = 64;
    ho.submissionSeconds = k == 0 ? 1e9 : 1e-6;
    HemicubeSource source(device(), geo, ho);
    source.computeRows(req, rows[k]);
    submissions[k] = source.submissions();
    longest[k] = source.longestSubmissionSeconds();
  }
  std::printf("24 hemicubes: %llu submissions (longest %.3f s) unsplit, %llu split (longest %.3f s)\n",
              (unsigned long long)submissions[0], longest[0], (unsigned long long)submissions[1], longest[1]);
  EXPECT_EQ(submissions[0], 2u);  // the probe of 2, then the other 22
  EXPECT_EQ(submissions[1], 23u);
  for (size_t i = 0; i < req.size(); ++i) {
    EXPECT_EQ(rows[0][i].element, rows[1][i].element);
    EXPECT_EQ(rows[0][i].factor, rows[1][i].factor);
  }
  EXPECT_LT(longest[0], 1.0);
}

// ---- Determinism and its cost ---------------------------------------------------------------

TEST(Determinism, FixedPointRowsAreBitwiseRepeatableAndFloatAtomicsCostLittle) {
  // "device" (64-bit fixed-point atomics) gives bitwise-identical rows from two sources;
  // "device_float" (float atomicAdd) agrees within 1e-6 per entry (float rounding of sums of
  // up to R^2 terms) but not bitwise. The accumulation kernel's device time per hemicube is
  // printed for both at R = 64, 128, 256: what determinism costs.
  if (!device().floatAtomics) GTEST_SKIP() << "no shaderBufferFloat32AtomicAdd on " << device().deviceName;
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 40}});
  Geometry geo = buildGeometry(scene);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < 16; ++p) req.push_back({p * 11 % uint32_t(geo.patches.size()), 5 + p});
  for (uint32_t R : {64u, 128u, 256u}) {
    double perHemicube[2];
    std::vector<SparseRow> first[2];
    size_t floatDiffering = 0;
    double worst = 0.0;
    for (int mode = 0; mode < 2; ++mode) {
      double best = 1e30;
      for (int run = 0; run < 2; ++run) {
        HemicubeOptions ho;
        ho.resolution = R;
        ho.floatAccumulate = mode == 1;
        HemicubeSource source(device(), geo, ho);
        std::vector<SparseRow> rows(req.size());
        source.computeRows(req, rows);
        best = std::min(best, source.stageTimes().at("accumulate_gpu") / double(req.size()));
        if (run == 0) {
          first[mode] = rows;
          continue;
        }
        for (size_t i = 0; i < rows.size(); ++i) {
          if (mode == 0) {
            EXPECT_EQ(rows[i].element, first[0][i].element) << "R " << R;
            EXPECT_EQ(rows[i].factor, first[0][i].factor) << "R " << R << ": fixed-point rows differ between runs";
          } else {
            floatDiffering += rows[i].factor != first[1][i].factor;
          }
        }
      }
      perHemicube[mode] = best;
    }
    for (size_t i = 0; i < req.size(); ++i) {
      ASSERT_EQ(first[0][i].element, first[1][i].element);
      for (size_t k = 0; k < first[0][i].factor.size(); ++k)
        worst = std::max(worst, double(std::abs(first[0][i].factor[k] - first[1][i].factor[k])));
    }
    std::printf("R %3u: accumulate %.3f ms/hemicube fixed-point (device), %.3f ms float atomics (device_float), "
                "ratio %.2f; float vs fixed max |dF| %.1e; float rows differing between runs: %zu of %zu\n",
                R, 1e3 * perHemicube[0], 1e3 * perHemicube[1], perHemicube[0] / perHemicube[1], worst, floatDiffering,
                req.size());
    EXPECT_LT(worst, 1e-6);
  }
}

// ---- Scale --------------------------------------------------------------------------------

TEST(Scale, TheSameSceneAtAThousandthAndTenThousandTimesItsSizeGivesTheSameRadiosity) {
  // Form factors are dimensionless and emission is per area: scaling every length leaves B
  // unchanged. The hemicube offset, near plane and depth are relative to the scene's diagonal,
  // so per-surface B must agree within 0.5% at 1e-3 and 1e4 times the size.
  Baked ref = bake(scaled("hard/contact.json", 1.0));
  std::map<std::string, double> at1;
  for (const char* s : {"floor", "ceiling", "left", "right", "back", "front", "box"}) at1[s] = meanB(ref, s);
  for (double k : {1e-3, 1e4}) {
    Baked b = bake(scaled("hard/contact.json", k));
    double worst = 0.0;
    for (const auto& [s, v] : at1) {
      double rel = std::abs(meanB(b, s) / v - 1.0);
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 5e-3) << s << " at scale " << k;
    }
    std::printf("scale %g: worst per-surface |B / B(1) - 1| = %.2e\n", k, worst);
  }
}

// ---- Contact and leaks ----------------------------------------------------------------------

TEST(Leaks, ADarkRoomSharingAWallWithALitRoomStaysDark) {
  // Two closed unit rooms side by side, a lamp in one. With a zero-thickness shared wall (two
  // back-to-back polygons in one plane) and with a wall 1e-4 of the room thick, no light may
  // reach the dark room: its mean B below 1e-6 of the lit room's (surfaces meet at seams
  // without sharing vertices; hemicube_source.h's skirts keep the seams closed). The lit side
  // of the shared wall must not lose to the coincident back face of the dark side: by symmetry
  // its B equals the lit room's other walls'; within 5% (lavapipe: 0.1%; an NVIDIA H100: 3%,
  // where coincident triangulations still tie on some pixels; without the back-face push 18%).
  for (const char* file : {"hard/two_rooms_shared_wall.json", "hard/two_rooms_thin_wall.json"}) {
    Baked b = bake(file);
    ASSERT_TRUE(allFinite(b));
    double darkMax = 0.0;
    double lit = meanB(b, "lit_"), dark = meanB(b, "dark_", &darkMax);
    std::printf("%s: lit room mean B %.4f, dark room mean %.2e (%.1e of lit), brightest dark element %.1e of lit\n",
                file, lit, dark, dark / lit, darkMax / lit);
    EXPECT_LT(dark, 1e-6 * lit) << file;
    double sides = (meanB(b, "lit_left") + meanB(b, "lit_back") + meanB(b, "lit_front")) / 3.0;
    std::printf("  lit side of the wall %.4f, the other walls %.4f (%+.2f%%)\n", meanB(b, "lit_right"), sides,
                100 * (meanB(b, "lit_right") / sides - 1));
    EXPECT_NEAR(meanB(b, "lit_right"), sides, 0.05 * sides) << file;
  }
}

TEST(Leaks, ContactAtConcaveAndConvexCornersLetsNoLightUnderOrIntoABox) {
  // A hollow box standing on the floor of a lit room: the floor under it (concave corners
  // where its walls meet the floor) and a probe inside it (behind convex corners) see no light:
  // below 1e-6 of the floor's mean B. The room's walls all end in concave corners: each wall's
  // B is finite and positive.
  Baked b = bake("hard/contact.json");
  ASSERT_TRUE(allFinite(b));
  double floor = meanB(b, "floor"), underMax = 0.0, insideMax = 0.0;
  double under = meanB(b, "under_box", &underMax), inside = meanB(b, "inside_box", &insideMax);
  std::printf("contact: floor B %.4f, under the box %.1e (max %.1e), inside %.1e (max %.1e)\n", floor, under,
              underMax, inside, insideMax);
  EXPECT_LT(underMax, 1e-6 * floor);
  EXPECT_LT(insideMax, 1e-6 * floor);
  for (const char* s : {"left", "right", "back", "front", "ceiling", "box"}) EXPECT_GT(meanB(b, s), 0.0) << s;
}

// ---- Reflectance near 1 ---------------------------------------------------------------------

TEST(ReflectanceNearOne, AClosedBoxOfReflectance099ConvergesWithEnergyConserved) {
  // Hemicube rows of a closed box sum to 1 within 1e-4, so the energy invariant
  // sum(A B) + rho/(1-rho) sum(A dB) = sum(A E)/(1-rho) holds after every shot within 1e-3
  // (rows' deficits add up over ~1/(1-rho) bounces); the bake converges with finite B.
  Scene scene = loadScene(scenePath("hard/closed_box_rho099.json"));
  Geometry g = buildGeometry(scene);
  HemicubeSource source(device(), g, optionsFor(scene));
  SolveOptions so;
  so.tolerance = scene.solver.tolerance;
  ProgressiveSolver solver(scene, g, source, so);
  const double rho = 0.99;
  glm::dvec3 E(0.0);
  for (const Element& e : g.elements) E += e.area * scene.materials[e.material].emission;
  solver.begin();
  double worst = 0.0;
  int64_t shots = 0;
  while (solver.step()) {
    ++shots;
    double lhs = 0.0;
    for (size_t i = 0; i < g.elements.size(); ++i)
      lhs += g.elements[i].area * (solver.radiosity()[i].x + rho / (1 - rho) * solver.unshot()[i].x);
    worst = std::max(worst, std::abs(lhs / (E.x / (1 - rho)) - 1.0));
  }
  Solution sol = solver.finish(solver.unshotFraction() < so.tolerance ? StopReason::Converged : StopReason::MaxShots);
  EXPECT_EQ(sol.reason, StopReason::Converged);
  double sumAB = 0.0;
  for (size_t i = 0; i < g.elements.size(); ++i) {
    ASSERT_TRUE(std::isfinite(sol.B[i].x));
    sumAB += g.elements[i].area * sol.B[i].x;
  }
  std::printf("rho 0.99 hemicube box: %lld shots, %llu hemicubes, worst energy-invariant error %.2e, "
              "sum(A B) / furnace %.4f\n",
              (long long)shots, (unsigned long long)sol.rowsComputed, worst, sumAB / (E.x / (1 - rho)));
  EXPECT_LT(worst, 1e-3);
}

// ---- Degenerate geometry ----------------------------------------------------------------------

TEST(Degenerate, ZeroAreaSliverDuplicateAndOverlappingPolygonsBakeDeterministicallyWithoutNaN) {
  // scenes/hard/degenerate.json: a pentagon whose last fan triangle has zero area, a sliver
  // triangle, a duplicated square and two coplanar overlapping squares. Each is warned with
  // its path; two bakes give bitwise-equal B, every value finite and >= 0.
  Scene scene = loadScene(scenePath("hard/degenerate.json"));
  std::vector<std::string> w = sceneWarnings(scene);
  for (const char* what : {"/surfaces/6: surface 'zero_area_fan': its fan triangle (0, 3, 4) has zero area",
                           "/surfaces/7: surface 'sliver': its fan triangle (0, 1, 2) is a sliver",
                           "/surfaces/9: surface 'square_duplicate' duplicates /surfaces/8",
                           "/surfaces/11: surface 'overlap_b' overlaps /surfaces/10"})
    EXPECT_EQ(std::count_if(w.begin(), w.end(), [&](const std::string& s) { return s.find(what) != std::string::npos; }),
              1)
        << what << "\n" << ::testing::PrintToString(w);
  Baked a = bake(scene), b = bake(scene);
  ASSERT_TRUE(allFinite(a));
  EXPECT_EQ(a.sol.B, b.sol.B);
  EXPECT_EQ(a.sol.shots, b.sol.shots);
  std::printf("degenerate: square %.4f, its duplicate %.4f, overlap a %.4f, b %.4f, sliver %.4f\n", meanB(a, "square"),
              meanB(a, "square_duplicate"), meanB(a, "overlap_a"), meanB(a, "overlap_b"), meanB(a, "sliver"));
}

// ---- Tiny beside huge ---------------------------------------------------------------------------

namespace {
// Differential area to a polygon (Lambert's contour formula), for the analytic answers.
double pointToPolygon(const glm::dvec3& x, const glm::dvec3& n, const std::vector<glm::dvec3>& poly) {
  double sum = 0.0;
  for (size_t k = 0; k < poly.size(); ++k) {
    glm::dvec3 a = poly[k] - x, b = poly[(k + 1) % poly.size()] - x, c = glm::cross(a, b);
    if (glm::length(c) > 0) sum += std::atan2(glm::length(c), glm::dot(a, b)) * glm::dot(n, c / glm::length(c));
  }
  return std::abs(sum) / (2 * std::numbers::pi);
}
}  // namespace

TEST(TinyBesideHuge, ATinyLampOverAHugeFloorDeliversItsPowerAndAHugeSkyLightsATinyProbe) {
  // A 0.01 x 0.01 lamp (E = 1e4) one unit above a 100 x 100 floor of 5 x 5 elements (rho
  // 0.5): the floor receives rho E A F with F the lamp-centre-to-floor factor (0.9998): within
  // 1%. And a 0.1 x 0.1 probe one unit under a 20 x 20 sky of 2 x 2 patches (E = 1): B = rho E F
  // with F the probe-centre-to-sky factor (0.992). A sky patch is wider than its distance to
  // the probe, so one hemicube at its centre misjudges it (the midpoint rule: -20% measured);
  // with 16 stratified hemicubes per patch (hemicube_samples) within 10%.
  Baked lamp = bake("hard/tiny_lamp_huge_floor.json");
  ASSERT_TRUE(allFinite(lamp));
  const std::vector<glm::dvec3> floorPoly = lamp.scene.surfaces[0].polygon;
  double F = pointToPolygon({0, 1, 0}, {0, -1, 0}, floorPoly);
  double received = 0.0;
  for (size_t i = 0; i < lamp.geo.elements.size(); ++i)
    if (lamp.geo.elements[i].surface == 0) received += lamp.geo.elements[i].area * lamp.sol.B[i].x;
  double expected = 0.5 * 1e4 * 1e-4 * F;
  std::printf("tiny lamp: floor receives %.5f (expected rho E A F = %.5f, %+.2f%%)\n", received, expected,
              100 * (received / expected - 1));
  EXPECT_NEAR(received, expected, 0.01 * expected);

  Baked sky = bake("hard/huge_sky_tiny_probe.json");
  ASSERT_TRUE(allFinite(sky));
  double probe = meanB(sky, "probe"), want = 0.5 * pointToPolygon({0, 0, 0}, {0, 1, 0}, sky.scene.surfaces[0].polygon);
  std::printf("tiny probe under a huge sky: B %.4f (expected rho E F = %.4f, %+.1f%%)\n", probe, want,
              100 * (probe / want - 1));
  EXPECT_NEAR(probe, want, 0.10 * want);
}

TEST(FacingAway, AnEmitterFacingAwayFromEverythingLightsNothing) {
  // The lamp faces up into empty space above the floor: its hemicube sees nothing, the floor
  // stays exactly 0, the unshot power leaves the scene and the solve converges.
  Baked b = bake("hard/emitter_facing_away.json");
  EXPECT_EQ(b.sol.reason, StopReason::Converged);
  double floorMax = 0.0;
  EXPECT_EQ(meanB(b, "floor", &floorMax), 0.0);
  EXPECT_EQ(floorMax, 0.0);
  EXPECT_LT(b.sol.unshotFraction, 1e-12);
}

TEST(Limits, AHemicubeBeyondTheDevicesImageLimitIsAnInputError) {
  Scene scene = loadScene(scenePath("closed_box.json"));
  Geometry g = buildGeometry(scene);
  HemicubeOptions ho;
  ho.resolution = HemicubeSource::maxResolution(device()) + 2;
  EXPECT_THROW({ HemicubeSource s(device(), g, ho); }, InputError);
  ho.resolution = 0;
  EXPECT_THROW({ HemicubeSource s(device(), g, ho); }, InputError);
}

// ---- Invariants on every test scene ------------------------------------------------------------

TEST(Invariants, RowSumsAndReciprocityOnEveryTestScene) {
  // For every scene in scenes/ and scenes/hard/ (coarsened to at most ~200 patches, R = 64):
  // every row sums to at most 1 + 1e-4 (the fixed-point weights sum to exactly 1); in the
  // closed scenes to 1 within 1e-4. Reciprocity A_i F_ij = A_j F_ji wherever both rows exist:
  // the hemicube is a point-to-area estimate (from the patch centroid, visibility included)
  // with pixel aliasing, so it holds in aggregate: sum |A_i F_ij - A_j F_ji| / sum (A_i F_ij +
  // A_j F_ji) over all pairs below 10%; and in unoccluded scenes, for pairs more than 3 patch
  // diameters apart with at least 20 pixels' worth of factor, each within 25%.
  // Closed: every hemicube pixel sees the front of an element. Rooms with a lamp or a box
  // inside are not (a patch of the ceiling sees the lamp's back). Unoccluded: no surface hides
  // part of another from a patch, so point-to-area reciprocity is not also spoilt by
  // visibility seen from the centroid only.
  const std::set<std::string> closed = {"closed_box.json", "closed_box_rho099.json"};
  const std::set<std::string> unoccluded = {"closed_box.json", "closed_box_rho099.json", "parallel_squares.json",
                                            "perpendicular_squares.json"};
  std::vector<fs::path> files;
  for (const char* dir : {"", "hard"})
    for (const auto& e : fs::directory_iterator(fs::path(RADIOSITY_SCENES_DIR) / dir))
      if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    Scene scene = loadScene(file.string(), {{"solver.hemicube_resolution", 64}});
    if (countMesh(scene).patches > 200) {
      double grow = std::sqrt(double(countMesh(scene).patches) / 150.0);
      scene = loadScene(file.string(), {{"solver.hemicube_resolution", 64},
                                        {"solver.patch_size", scene.solver.patch_size * grow},
                                        {"solver.element_size", scene.solver.element_size * grow}});
    }
    Geometry g = buildGeometry(scene);
    HemicubeSource source(device(), g, optionsFor(scene));
    std::vector<ShooterRequest> req;
    for (uint32_t p = 0; p < g.patches.size(); ++p)
      if (g.patches[p].area > 0) req.push_back({p, 1 + p});
    std::vector<SparseRow> rows(req.size());
    source.computeRows(req, rows);
    double maxSum = 0.0, worstClosed = 0.0;
    std::map<std::pair<uint32_t, uint32_t>, double> F;  // patch -> patch
    for (size_t k = 0; k < req.size(); ++k) {
      double s = rows[k].sum();
      maxSum = std::max(maxSum, s);
      worstClosed = std::max(worstClosed, std::abs(s - 1.0));
      for (size_t i = 0; i < rows[k].element.size(); ++i)
        F[{req[k].patch, g.elements[rows[k].element[i]].patch}] += rows[k].factor[i];
    }
    double diff = 0.0, total = 0.0, worstFar = 0.0;
    const double pixel = 4.0 / (M_PI * 64 * 64);
    for (const auto& [ij, fij] : F) {
      auto [i, j] = ij;
      if (i >= j) continue;
      auto back = F.find({j, i});
      if (back == F.end()) continue;
      double a = g.patches[i].area * fij, b = g.patches[j].area * back->second;
      diff += std::abs(a - b);
      total += a + b;
      double d = glm::distance(g.patches[i].centroid, g.patches[j].centroid);
      double diam = std::sqrt(std::max(g.patches[i].area, g.patches[j].area) * 2.0);
      if (d > 3 * diam && std::min(fij, back->second) > 20 * pixel)
        worstFar = std::max(worstFar, std::abs(a - b) / (0.5 * (a + b)));
    }
    double aggregate = total > 0 ? diff / total : 0.0;
    const std::string name = file.filename().string();
    const bool isClosed = closed.count(name) > 0;
    std::printf("%-28s %4zu rows: max row sum %.6f%s, reciprocity aggregate %.2f%%, worst far pair %.1f%%\n",
                name.c_str(), rows.size(), maxSum,
                isClosed ? (", closed: worst |sum - 1| " + std::to_string(worstClosed)).c_str() : "", 100 * aggregate,
                100 * worstFar);
    EXPECT_LE(maxSum, 1.0 + 1e-4) << name;
    if (isClosed) {
      EXPECT_LT(worstClosed, 1e-4) << name;
    }
    EXPECT_LT(aggregate, 0.10) << name;
    if (unoccluded.count(name)) {
      EXPECT_LT(worstFar, 0.25) << name;
    }
  }
}
