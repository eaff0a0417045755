// The adaptive bake (formfactor/direct_first_source.h, solve/adaptive_display.h) on the default
// device (lavapipe in CI): elements far smaller than a hemicube pixel's footprint still get
// what the ray caster gives them, where plain hemicube rows give some nothing and some double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <map>
#include <memory>
#include <tuple>

#include <nlohmann/json.hpp>

#include "formfactor/direct_first_source.h"
#include "formfactor/hybrid_source.h"
#include "formfactor/raycast_source.h"
#include "formfactor/receiver_split.h"
#include "hemicube_source.h"
#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/adaptive_display.h"
#include "solve/progressive.h"

#include "raster/raster_device.h"
#include "test_support.h"

using namespace rad;

namespace {

// A closed unit box, white (rho 0.5), lit by one lamp of 1/4 x 1/4 under the middle of its top;
// patches 1/4, elements 1/48, hemicube R = 24: from a shooter half a unit away one pixel of the
// top face spans 1/24, so an element is a quarter of a pixel and catches 0, 1 or 2 of them.
Scene tinyElementsBox() {
  using nlohmann::json;
  auto quad = [](json a, json b, json c, json d) { return json::array({a, b, c, d}); };
  json j = {{"materials",
             {{"white", {{"reflectance", {0.5, 0.5, 0.5}}}},
              {"lamp", {{"reflectance", {0.5, 0.5, 0.5}}, {"emission", {1, 1, 1}}}}}},
            {"surfaces",
             {{{"name", "bottom"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0})}},
              {{"name", "top"}, {"material", "white"}, {"polygon", quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1})}},
              {{"name", "lamp"}, {"material", "lamp"},
               {"polygon", quad({0.375, 0.999, 0.375}, {0.625, 0.999, 0.375}, {0.625, 0.999, 0.625}, {0.375, 0.999, 0.625})}},
              {{"name", "front"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0})}},
              {{"name", "back"}, {"material", "white"}, {"polygon", quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1})}},
              {{"name", "left"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1})}},
              {{"name", "right"}, {"material", "white"}, {"polygon", quad({1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0})}}}},
            {"solver",
             {{"patch_size", 0.25}, {"element_size", 1.0 / 48}, {"hemicube_resolution", 24}, {"tolerance", 1e-4}}}};
  return parseScene(j.dump(), "tiny_elements_box.json");
}

// Grid vertices at least two elements away from their face's border (where a vertex average
// and a value at the vertex legitimately differ by the gradient across the border).
std::vector<uint32_t> interiorVertices(const Geometry& g) {
  std::vector<uint32_t> out;
  for (uint32_t v = 0; v < g.vertices.size(); ++v) {
    const glm::dvec3& p = g.vertices[v];
    int inside = 0;
    for (int k = 0; k < 3; ++k) inside += (p[k] > 2.5 / 48 && p[k] < 1 - 2.5 / 48) ? 1 : 0;
    if (inside == 2 && g.vertexSurface[v] != 6) out.push_back(v);  // on a face (not the lamp)
  }
  return out;
}

// The vertices compared: interior ones (interiorVertices) with B at least a tenth of the mean,
// not beside elements nothing can light (the ceiling above the lamp: there the reference's
// plain vertex average mixes in their zeros, which the adaptive display does not).
std::vector<uint32_t> comparedVertices(const Geometry& geo, const std::vector<glm::dvec3>& refVertex,
                                       const std::vector<uint8_t>& hidden) {
  std::vector<uint8_t> besideHidden(geo.vertices.size(), 0);
  for (size_t i = 0; i < geo.elements.size(); ++i)
    if (hidden[i])
      for (uint32_t k = 0; k < geo.elements[i].vertexCount; ++k) besideHidden[geo.elements[i].vertex[k]] = 1;
  double meanRef = 0.0;
  for (const glm::dvec3& b : refVertex) meanRef += b.x / double(refVertex.size());
  std::vector<uint32_t> out;
  for (uint32_t v : interiorVertices(geo))
    if (refVertex[v].x >= 0.1 * meanRef && !besideHidden[v]) out.push_back(v);
  return out;
}

// The adaptive bake of the box, emitters ray-cast and every other shooter's rows from `inner`,
// shown at the grid vertices (depth 0: no split): its worst relative error against refVertex.
double worstAdaptiveError(const Scene& scene, const Geometry& geo, std::unique_ptr<FormFactorSource> inner,
                          const std::vector<glm::dvec3>& refVertex) {
  auto rc = std::make_unique<RaycastSource>(geo, RaycastOptions{16});
  const RaycastSource& embreeOwner = *rc;
  DirectFirstSource source(scene, geo, std::move(inner), std::move(rc));
  const Solution solution = ProgressiveSolver(scene, geo, source, testing_support::solveOptions(scene)).solve();
  AdaptiveDisplayOptions ao;
  ao.maxDepth = 0;
  ao.indirectSmoothing = indirectSmoothingLength(geo.diagonal, 24, 1.0 / 48);
  ao.elementSize = 1.0 / 48;
  const AdaptiveDisplay shown =
      buildAdaptiveDisplay(scene, geo, embreeOwner.embree(), solution.B, source.directIrradiance(), source.hidden(), ao);
  EXPECT_EQ(shown.radiosity.size(), geo.vertices.size()) << "depth 0: the display vertices are the grid's";
  // Display vertices come in their own order: find each grid vertex's by position (a corner's
  // position is the grid vertex's, bit for bit).
  std::map<std::tuple<double, double, double>, uint32_t> byPosition;
  for (uint32_t d = 0; d < shown.mesh.geometry.vertices.size(); ++d) {
    const glm::dvec3& p = shown.mesh.geometry.vertices[d];
    byPosition[{p.x, p.y, p.z}] = d;
  }
  double worst = 0.0;
  for (uint32_t v : comparedVertices(geo, refVertex, source.hidden())) {
    const auto it = byPosition.find({geo.vertices[v].x, geo.vertices[v].y, geo.vertices[v].z});
    if (it == byPosition.end()) return INFINITY;
    worst = std::max(worst, std::abs(shown.radiosity[it->second].x / refVertex[v].x - 1.0));
  }
  return worst;
}

TEST(Adaptive, ElementsSmallerThanAPixelGetTheRayCastValue) {
  const Scene scene = tinyElementsBox();
  const Geometry geo = buildGeometry(scene);
  const SolveOptions so = testing_support::solveOptions(scene);

  // The reference: ray-cast rows with 32 shadow rays, shown as the bake shows them. Its own
  // error: within 0.83% of 128 rays' at every compared vertex (rms 0.03%; 2026-12-18).
  RaycastSource reference(geo, {32});
  const Solution ref = ProgressiveSolver(scene, geo, reference, so).solve();
  const std::vector<glm::dvec3> refVertex = vertexAverage(geo, ref.B);

  // Plain hemicube rows, as the uniform bake has them: aliasing, for contrast.
  HemicubeOptions ho;
  ho.resolution = 24;
  HemicubeSource plain(device(), geo, ho);
  const Solution uniform = ProgressiveSolver(scene, geo, plain, so).solve();
  const std::vector<glm::dvec3> uniformVertex = vertexAverage(geo, uniform.B);
  double worstUniform = 0.0;
  for (uint32_t v : comparedVertices(geo, refVertex, std::vector<uint8_t>(geo.elements.size(), 0)))
    worstUniform = std::max(worstUniform, std::abs(uniformVertex[v].x / refVertex[v].x - 1.0));

  // The display's own error: the adaptive display of exact (ray-cast) rows. Measured 1.25%
  // (2026-12-18; 3.33% when the indirect was diffused over the vertex graph, 0.75% unsmoothed):
  // what the smoothing's fitted planes miss of the field's curvature near the walls.
  const double worstExactRows =
      worstAdaptiveError(scene, geo, std::make_unique<RaycastSource>(geo, RaycastOptions{16}), refVertex);
  EXPECT_LT(worstExactRows, 0.015) << "adaptive display of ray-cast rows";
  // The bake's rows: hemicube rows split over the receivers by analytic factors where elements
  // catch less than a pixel (formfactor/receiver_split.h), their near field
  // (AdaptiveSettings::near_field) ray-cast.
  ASSERT_TRUE(splitsReceivers(geo.diagonal, 24, 1.0 / 48)) << "the bake splits these rows";
  auto split = std::make_unique<ReceiverSplitSource>(std::make_unique<HemicubeSource>(device(), geo, ho), geo, 24);
  const double worstAdaptive = worstAdaptiveError(
      scene, geo,
      std::make_unique<HybridSource>(std::move(split), std::make_unique<RaycastSource>(geo, RaycastOptions{16}), geo,
                                     AdaptiveSettings{}.near_field),
      refVertex);
  // Measured 1.47% (2026-12-18), of which the display's own part is 1.25%. Without the split
  // 3.84% (the hemicube's 0 or 1 pixel per element, at a sixteenth of a pixel each, on the
  // ceiling 3 elements from the walls and beside the lamp); split without the lit share (the
  // ceiling above the lamp, hidden, then took a share of the ceiling's pixels) 3.42%.
  EXPECT_LT(worstAdaptive, 0.02) << "adaptive display against ray-cast rows";
  // The scene really is one where hemicube rows alias: the plain bake is off by more.
  EXPECT_GT(worstUniform, 0.05) << "plain hemicube rows at a quarter pixel per element";
  std::printf("worst vertex error: plain hemicube %.2f%%, adaptive %.2f%% (of exact rows %.2f%%)\n", 100 * worstUniform,
              100 * worstAdaptive, 100 * worstExactRows);
}

}  // namespace
