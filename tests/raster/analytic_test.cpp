// raster/ floor on the default device (lavapipe in CI): hemicube form factors against closed
// forms, closed-box invariants, and the device accumulation against the CPU's.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "context.h"
#include "mesh/geometry.h"
#include "formfactor/hemicube.h"
#include "hemicube_source.h"
#include "solve/progressive.h"
#include "scene/scene.h"

#include <nlohmann/json.hpp>

#include "test_support.h"
#include "raster/raster_device.h"

using namespace rad;

namespace {

using testing_support::scenePath;


struct Baked {
  Scene scene;
  Geometry geo;
  Solution sol;
};

Baked bake(const char* file, std::vector<Override> overrides = {}) {
  Baked b{loadScene(scenePath(file), overrides), {}, {}};
  b.geo = buildGeometry(b.scene);
  HemicubeOptions ho;
  ho.resolution = uint32_t(b.scene.solver.hemicube_resolution);
  HemicubeSource source(device(), b.geo, ho);
  SolveOptions so = testing_support::solveOptions(b.scene);
  b.sol = ProgressiveSolver(b.scene, b.geo, source, so).solve();
  return b;
}

// Area-weighted mean radiosity (one channel) of the surfaces called `name`.
double meanB(const Baked& b, const std::string& name, int channel = 0) {
  return testing_support::surfaceMean(b.scene, b.geo, b.sol.B, name, channel);
}

}  // namespace

TEST(Hemicube, ParallelUnitSquaresMatchHowellC11) {
  // Emitter E = 1, reflectance 0, cut into 0.05 patches; receiver reflectance 0.5 one unit away.
  // Mean B_receiver = rho E F with F = 0.19982 (Howell C-11). Tolerance 1% at R = 256.
  Baked b = bake("parallel_squares.json");
  EXPECT_EQ(b.sol.reason, StopReason::Converged);
  double F = meanB(b, "receiver") / 0.5;
  EXPECT_NEAR(F, 0.19982, 0.01 * 0.19982);
  std::printf("parallel squares: F = %.5f (analytic 0.19982, error %+.2f%%)\n", F, 100 * (F / 0.19982 - 1));
}

TEST(Hemicube, PerpendicularSquaresSharingAnEdgeMatchHowellC14) {
  // Same, receiver perpendicular and sharing an edge: F = 0.20004 (Howell C-14), within 2%.
  Baked b = bake("perpendicular_squares.json");
  double F = meanB(b, "receiver") / 0.5;
  EXPECT_NEAR(F, 0.20004, 0.02 * 0.20004);
  std::printf("perpendicular squares: F = %.5f (analytic 0.20004, error %+.2f%%)\n", F, 100 * (F / 0.20004 - 1));
}

TEST(Hemicube, ClosedBoxOfEmittersReachesTheFurnaceAnswer) {
  // Every surface emits E = 1 with reflectance 0.5 in a closed box: B = E / (1 - rho) = 2
  // everywhere (each row sums to 1). Within 1% on every surface's mean. Single elements stray
  // further (within 10%): an element beside a corner receives through point-to-area factors
  // from patch centres, which reciprocity does not balance exactly; the near field is where the
  // hemicube is worst.
  Baked b = bake("closed_box.json");
  for (const char* face : {"bottom", "top", "front", "back", "left", "right"})
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(meanB(b, face, c), 2.0, 0.02) << face;
  double lo = 1e30, hi = -1e30;
  for (const auto& B : b.sol.B) {
    lo = std::min(lo, B.x);
    hi = std::max(hi, B.x);
  }
  std::printf("closed box: element B in [%.5f, %.5f] (furnace answer 2)\n", lo, hi);
  EXPECT_GT(lo, 2.0 * 0.90);
  EXPECT_LT(hi, 2.0 * 1.10);
}

TEST(Hemicube, RowsInAClosedBoxSumToOne) {
  // Inside a closed box every hemicube pixel sees some element: each row sums to 1 within 1e-4.
  Scene scene = loadScene(scenePath("closed_box.json"));
  Geometry geo = buildGeometry(scene);
  HemicubeOptions ho;
  ho.resolution = 128;
  HemicubeSource source(device(), geo, ho);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); ++p) req.push_back({p, 1000 + p});
  std::vector<SparseRow> rows(req.size());
  source.computeRows(req, rows);
  double worst = 0.0;
  for (const SparseRow& r : rows) worst = std::max(worst, std::abs(r.sum() - 1.0));
  std::printf("closed box: %zu rows, worst |row sum - 1| = %.2e\n", rows.size(), worst);
  EXPECT_LT(worst, 1e-4);
}

TEST(Hemicube, DeviceRowsEqualCpuAccumulationOfTheSameItemBuffers) {
  // The rendered item buffers, read back and summed on the CPU in double with the analytic
  // delta form factors, give the device's compact rows within 1e-6.
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 40}});
  Geometry geo = buildGeometry(scene);
  HemicubeOptions ho;
  ho.resolution = 64;
  ho.keepItems = true;
  HemicubeSource source(device(), geo, ho);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size() && req.size() < 6; p += 7) req.push_back({p, p});
  std::vector<SparseRow> rows(req.size());
  source.computeRows(req, rows);
  const uint32_t R = source.resolution();
  const std::vector<uint32_t>& items = source.lastItems();
  ASSERT_EQ(items.size(), size_t(5) * R * R * req.size());
  double total = 0.0;
  for (int face = 0; face < 5; ++face)
    for (uint32_t r = 0; r < (face ? R / 2 : R); ++r)
      for (uint32_t c = 0; c < R; ++c)
        total += face ? deltaFormFactorSide(int(R), c, r) : deltaFormFactorTop(int(R), c, r);
  size_t covered = 0;
  for (size_t s = 0; s < req.size(); ++s) {
    std::vector<double> ref(geo.elements.size(), 0.0);
    for (int face = 0; face < 5; ++face)
      for (uint32_t r = 0; r < (face ? R / 2 : R); ++r)
        for (uint32_t c = 0; c < R; ++c) {
          uint32_t id = items[((s * 5 + face) * R + r) * R + c];
          if (id == kNoElement) continue;
          ASSERT_LT(id, geo.elements.size());
          ref[id] += (face ? deltaFormFactorSide(int(R), c, r) : deltaFormFactorTop(int(R), c, r)) / total;
        }
    std::vector<double> got(geo.elements.size(), 0.0);
    for (size_t k = 0; k < rows[s].element.size(); ++k) got[rows[s].element[k]] = rows[s].factor[k];
    for (size_t e = 0; e < ref.size(); ++e) {
      EXPECT_NEAR(got[e], ref[e], 1e-6) << "shooter " << s << " element " << e;
      covered += ref[e] > 0;
    }
  }
  EXPECT_GT(covered, 10u) << "the hemicubes should see many elements";
}

TEST(Hemicube, SeesFrontsOfPolygonsAndNotTheirBacks) {
  // A square in front of a shooter facing it receives; the same square turned away occludes
  // (a one-sided polygon) but receives nothing.
  for (bool facing : {true, false}) {
    std::string recv = facing ? "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]" : "[[0,0,1],[1,0,1],[1,1,1],[0,1,1]]";
    std::string json = R"({"materials": {"e": {"reflectance": [0,0,0], "emission": [1,1,1]},
                                         "g": {"reflectance": [0.5,0.5,0.5]}},
      "surfaces": [{"name": "emitter", "material": "e", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
                   {"name": "receiver", "material": "g", "polygon": )" +
                       recv + R"(}],
      "solver": {"patch_size": 1, "element_size": 1}})";
    Scene scene = parseScene(json, "inline.json");
    Geometry geo = buildGeometry(scene);
    HemicubeOptions ho;
    ho.resolution = 32;
    HemicubeSource source(device(), geo, ho);
    std::vector<ShooterRequest> req = {{0, 1}};
    std::vector<SparseRow> rows(1);
    source.computeRows(req, rows);
    if (facing) {
      ASSERT_EQ(rows[0].element.size(), 1u);
      // Point-to-square factor from the centre of one unit square to the one above: 0.2395.
      EXPECT_NEAR(rows[0].factor[0], 0.2395, 0.01);
    } else {
      EXPECT_TRUE(rows[0].element.empty());
    }
  }
}
