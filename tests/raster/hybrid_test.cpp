// The hybrid source (hemicube rows, near field ray-cast) on the default device (lavapipe in
// CI) against the pure hemicube and the ray caster: closer to the analytic answer where the
// hemicube's point-to-area factor is worst, and the three methods agreeing on the Cornell box.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "context.h"
#include "mesh/geometry.h"
#include "hemicube_source.h"
#include "formfactor/direct_first_source.h"
#include "formfactor/hidden_elements.h"
#include "formfactor/receiver_split.h"
#include "formfactor/hybrid_source.h"
#include "solve/progressive.h"
#include "formfactor/raycast_source.h"
#include "scene/scene.h"

#include "block_box.h"
#include "test_support.h"
#include "raster/raster_device.h"

using namespace rad;

namespace {

using testing_support::scenePath;


struct Bakes {
  Scene scene;
  Geometry geo;
  Solution hemicube, raycast, hybrid;
};

Solution solve(const Bakes& b, FormFactorSource& source) {
  SolveOptions so = testing_support::solveOptions(b.scene);
  return ProgressiveSolver(b.scene, b.geo, source, so).solve();
}

// The same scene solved with each method, at the scene's hemicube resolution.
Bakes bakeAll(const char* file, const std::vector<Override>& overrides) {
  Bakes b{loadScene(scenePath(file), overrides), {}, {}, {}, {}};
  b.geo = buildGeometry(b.scene);
  HemicubeOptions ho;
  ho.resolution = uint32_t(b.scene.solver.hemicube_resolution);
  HemicubeSource hemicube(device(), b.geo, ho);
  RaycastSource raycast(b.geo, {b.scene.solver.raycast.shadow_rays});
  HybridSource hybrid(hemicube, raycast, b.geo, b.scene.solver.hybrid.near_field);
  b.hemicube = solve(b, hemicube);
  b.raycast = solve(b, raycast);
  b.hybrid = solve(b, hybrid);
  return b;
}

// Area-weighted mean radiosity of one channel over the surfaces called `name`.
double meanB(const Bakes& b, const Solution& s, const std::string& name, int channel = 0) {
  return testing_support::surfaceMean(b.scene, b.geo, s.B, name, channel);
}

}  // namespace

TEST(Hybrid, CloserThanTheHemicubeOnPerpendicularSquares) {
  // Perpendicular unit squares sharing an edge, F = 0.20004 (Howell C-14), mean B_receiver =
  // 0.5 F, R = 256 for both methods. The emitter as one patch: its hemicube measures the
  // point-to-area factor from its centre, 0.1901 (5% low); every receiver element lies in the
  // hybrid's near field, so it gets the area factor within 0.5%.
  const double exact = 0.20004;
  Bakes one = bakeAll("perpendicular_squares.json", {{"solver.patch_size", 1}, {"solver.element_size", 0.0625}});
  double Fh = meanB(one, one.hemicube, "receiver") / 0.5, Fy = meanB(one, one.hybrid, "receiver") / 0.5;
  std::printf("perpendicular squares, one patch: hemicube F = %.5f (%+.2f%%), hybrid %.5f (%+.2f%%)\n", Fh,
              100 * (Fh / exact - 1), Fy, 100 * (Fy / exact - 1));
  EXPECT_NEAR(Fh, 0.1901, 0.005) << "the centre's point-to-area factor";
  EXPECT_LT(std::abs(Fy - exact), std::abs(Fh - exact));
  EXPECT_NEAR(Fy, exact, 0.005 * exact);

  // Patches 0.25: over 16 shooters the hemicube's total error mostly cancels (near receivers
  // seen too little from each centre, far ones too much), but the strip of receiver elements
  // along the shared edge stays dark. Against that strip's exact mean (Lambert's factor
  // integrated over it, 32 x 128 points) the hemicube is off by more than 20% and the hybrid
  // by less than 2%; both keep the mean within 0.5%.
  Bakes b = bakeAll("perpendicular_squares.json", {{"solver.patch_size", 0.25}, {"solver.element_size", 0.0625}});
  const std::vector<glm::dvec3> emitter = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};
  double strip = 0.0;
  for (int i = 0; i < 32; ++i)
    for (int k = 0; k < 128; ++k)
      strip += pointToPolygonFactor({0.0, 0.0625 * (i + 0.5) / 32, (k + 0.5) / 128}, {1, 0, 0}, emitter);
  strip /= 32 * 128;
  auto stripF = [&](const Solution& s) {
    double sum = 0.0, area = 0.0;
    for (size_t i = 0; i < b.geo.elements.size(); ++i) {
      const Element& e = b.geo.elements[i];
      if (b.scene.surfaces[e.surface].name != "receiver" || e.centroid.y > 0.0625) continue;
      sum += e.area * s.B[i].x / 0.5;
      area += e.area;
    }
    return sum / area;
  };
  double Sh = stripF(b.hemicube), Sy = stripF(b.hybrid);
  std::printf("perpendicular squares, patches 0.25: strip along the edge F = %.4f exact, hemicube %.4f (%+.1f%%), "
              "hybrid %.4f (%+.1f%%); mean hemicube %+.2f%%, hybrid %+.2f%%\n",
              strip, Sh, 100 * (Sh / strip - 1), Sy, 100 * (Sy / strip - 1),
              100 * (meanB(b, b.hemicube, "receiver") / 0.5 / exact - 1),
              100 * (meanB(b, b.hybrid, "receiver") / 0.5 / exact - 1));
  EXPECT_GT(std::abs(Sh / strip - 1), 0.2);
  EXPECT_LT(std::abs(Sy / strip - 1), 0.02);
  EXPECT_NEAR(meanB(b, b.hemicube, "receiver") / 0.5, exact, 0.005 * exact);
  EXPECT_NEAR(meanB(b, b.hybrid, "receiver") / 0.5, exact, 0.005 * exact);
}

TEST(Hybrid, ClosedBoxKeepsTheFurnaceAnswerWithLessSpreadThanTheHemicube) {
  // Every wall emits E = 1 with reflectance 0.5 inside a closed box: B = 2 everywhere. The
  // hybrid keeps each row's sum (the hemicube's, 1 here), so the mean stays 2 within 0.05%;
  // its near-field entries are exact, so no element strays more than 2.5% (the hemicube's
  // beside the edges: up to 8%), and the worst is under half the hemicube's.
  Bakes b = bakeAll("closed_box.json", {});
  auto stats = [&](const Solution& s, double& mean, double& worst) {
    double sum = 0.0, area = 0.0;
    worst = 0.0;
    for (size_t i = 0; i < b.geo.elements.size(); ++i) {
      sum += b.geo.elements[i].area * s.B[i].x;
      area += b.geo.elements[i].area;
      worst = std::max(worst, std::abs(s.B[i].x / 2.0 - 1));
    }
    mean = sum / area;
  };
  double mh, wh, my, wy;
  stats(b.hemicube, mh, wh);
  stats(b.hybrid, my, wy);
  std::printf("closed box: hemicube mean B %.5f, worst element %.2f%%; hybrid mean %.5f, worst %.2f%%\n", mh,
              100 * wh, my, 100 * wy);
  EXPECT_NEAR(my, 2.0, 0.0005 * 2.0);
  EXPECT_LT(wy, 0.025);
  EXPECT_LT(wy, 0.5 * wh);
}

TEST(Hybrid, CornellBoxHemicubeRaycastAndHybridAgreePerSurface) {
  // The Cornell box (patches 60, elements 20, R = 128) baked with each method: every surface's
  // mean radiosity, per channel, within 2% of the ray caster's. What remains is each method's
  // own discretization: the hemicube's point-to-area factors beside corners and contacts
  // (largest on the blocks: ~1.2%), less of it in the hybrid (~0.6%), and the ray caster's
  // point-sampled receivers.
  Bakes b = bakeAll("cornell_box.json", {{"solver.patch_size", 60}, {"solver.element_size", 20}});
  for (const Solution* s : {&b.hemicube, &b.raycast, &b.hybrid}) EXPECT_EQ(s->reason, StopReason::Converged);
  double worstHemicube = 0.0, worstHybrid = 0.0;
  for (const char* name :
       {"floor", "ceiling", "back_wall", "right_wall", "left_wall", "light", "short_block", "tall_block"})
    for (int c = 0; c < 3; ++c) {
      double ref = meanB(b, b.raycast, name, c);
      double h = meanB(b, b.hemicube, name, c), y = meanB(b, b.hybrid, name, c);
      EXPECT_NEAR(h, ref, 0.02 * ref) << name << " channel " << c << " hemicube";
      EXPECT_NEAR(y, ref, 0.02 * ref) << name << " channel " << c << " hybrid";
      worstHemicube = std::max(worstHemicube, std::abs(h / ref - 1));
      worstHybrid = std::max(worstHybrid, std::abs(y / ref - 1));
    }
  std::printf("cornell box, worst surface against raycast: hemicube %.2f%%, hybrid %.2f%%\n", 100 * worstHemicube,
              100 * worstHybrid);
}

TEST(Hybrid, APartlyHiddenPatchShootsFromItsLitPart) {
  // The block box's floor patches that the block's walls cross: given LitParts, the hybrid's
  // hemicube sits at the patch's shooting point (its lit part) and its near field is ray-cast
  // over the lit part only, so in the closed box each row sums to 1 within 0.005 (measured
  // 0.0003), and splits between the receiving surfaces as the ray caster's over the lit part
  // (64 shadow rays, the judge) within 0.05 of the row (measured 0.021: a point's view against
  // the lit part's); with 4 hemicubes a shooter too, each at the shooting point (the patch's grid
  // points may lie under the block). Without LitParts, hemicubes under the block see its inside
  // and the near field's rays from there are blocked: rows 0.5-0.8 short.
  // Patches of 1/8 and the adaptive bake's near field (2 diameters, 0.35 here): most of each
  // row is the hemicube's.
  Scene scene = testing_support::blockBox();
  scene.solver.patch_size = 1.0 / 8;
  const Geometry geo = buildGeometry(scene);
  const double kNearField = scene.solver.adaptive.near_field;
  RaycastSource judge(geo, {64});
  const LitParts parts = litParts(geo, judge.embree());
  judge.setLit(parts);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); ++p)
    if (parts.partlyHidden[p]) req.push_back({p, 11 + p});
  ASSERT_GE(req.size(), 4u);
  std::vector<SparseRow> reference(req.size());
  judge.computeRows(req, reference);
  auto bySurface = [&](const SparseRow& row) {
    std::map<std::string, double> sum;
    for (size_t k = 0; k < row.element.size(); ++k) sum[scene.surfaces[geo.elements[row.element[k]].surface].name] += row.factor[k];
    return sum;
  };
  for (uint32_t samples : {1u, 4u}) {
    HemicubeOptions ho;
    ho.resolution = 128;
    ho.samples = samples;
    HemicubeSource hemicube(device(), geo, ho);
    RaycastSource raycast(geo, {16});
    HybridSource hybrid(hemicube, raycast, geo, kNearField);
    std::vector<SparseRow> before(req.size()), after(req.size());
    hybrid.computeRows(req, before);
    hybrid.setLit(parts);
    hybrid.computeRows(req, after);
    double worstBefore = 0.0, worstAfter = 0.0, sumAfter = 0.0, sumBefore = 0.0;
    for (size_t s = 0; s < req.size(); ++s) {
      sumAfter = std::max(sumAfter, std::abs(after[s].sum() - 1.0));
      sumBefore = std::max(sumBefore, std::abs(before[s].sum() - 1.0));
      std::map<std::string, double> ref = bySurface(reference[s]), b = bySurface(before[s]), a = bySurface(after[s]);
      for (const auto& [name, f] : ref) {
        worstAfter = std::max(worstAfter, std::abs(a[name] - f));
        worstBefore = std::max(worstBefore, std::abs(b[name] - f));
      }
      EXPECT_NEAR(reference[s].sum(), 1.0, 0.05) << "the judge's own quadrature at the block's foot";
    }
    std::printf("%u hemicubes a shooter: worst per-surface difference against the judge %.4f, row sum %.4f "
                "(without LitParts %.4f, %.4f)\n", samples, worstAfter, sumAfter, worstBefore, sumBefore);
    EXPECT_LT(sumAfter, 0.005) << samples << " samples";
    EXPECT_LT(worstAfter, 0.05) << samples << " samples";
    EXPECT_GT(worstBefore, 0.2) << samples << " samples";
    EXPECT_GT(sumBefore, 0.3) << samples << " samples";
  }
}

TEST(Hybrid, TheAdaptiveChainHandsTheLitPartsToTheHemicube) {
  // The adaptive bake's sources as bake.cpp chains them where elements are smaller than a pixel:
  // DirectFirstSource over Hybrid(ReceiverSplit(Hemicube)). DirectFirstSource finds the hidden
  // parts itself and hands them down, so a partly hidden floor patch of the block box (patches
  // of 1/8) gets a row that sums to 1 within 0.005 in the closed box, as the hybrid's alone does
  // (APartlyHiddenPatchShootsFromItsLitPart); a link that dropped them would leave its hemicube
  // under the block and the row 0.5-0.8 short.
  Scene scene = testing_support::blockBox();
  scene.solver.patch_size = 1.0 / 8;
  const Geometry geo = buildGeometry(scene);
  HemicubeOptions ho;
  ho.resolution = 128;
  auto hemicube = std::make_unique<ReceiverSplitSource>(std::make_unique<HemicubeSource>(device(), geo, ho), geo, 128);
  auto hybrid = std::make_unique<HybridSource>(std::move(hemicube), std::make_unique<RaycastSource>(geo, RaycastOptions{16}),
                                               geo, scene.solver.adaptive.near_field);
  DirectFirstSource source(scene, geo, std::move(hybrid), std::make_unique<RaycastSource>(geo, RaycastOptions{16}));
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); ++p) {
    const Patch& patch = geo.patches[p];
    double lit = 0.0;
    for (uint32_t e = patch.firstElement; e < patch.firstElement + patch.elementCount; ++e)
      lit += source.hidden()[e] ? 0.0 : geo.elements[e].area;
    if (patch.centroid.y < 1e-9 && lit > 0.0 && lit < patch.area) req.push_back({p, 5 + p});
  }
  ASSERT_GE(req.size(), 4u);
  EXPECT_EQ(source.partlyHiddenPatches(), 12u) << "the floor patches the block's walls cross";
  std::vector<SparseRow> rows(req.size());
  source.computeRows(req, rows);
  double worst = 0.0;
  for (const SparseRow& row : rows) worst = std::max(worst, std::abs(row.sum() - 1.0));
  std::printf("partly hidden floor patches with hidden elements: %zu, worst |row sum - 1| %.4f\n", req.size(), worst);
  EXPECT_LT(worst, 0.005);
}
