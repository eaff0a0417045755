// formfactor/direct_light.h and the adaptive display's shading points, without a device.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "formfactor/direct_light.h"
#include "formfactor/embree_scene.h"
#include "mesh/display_mesh.h"
#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/adaptive_display.h"

namespace rad {
namespace {

using glm::dvec3;
using nlohmann::json;

json lightSurface(double y) {
  return {{"name", "light"},
          {"material", "light"},
          {"polygon", {{-0.25, y, 0.25}, {-0.25, y, -0.25}, {0.25, y, -0.25}, {0.25, y, 0.25}}}};
}

Scene sceneOf(const json& surfaces, double patchSize) {
  const json j = {{"materials",
                   {{"white", {{"reflectance", {0.75, 0.75, 0.75}}}},
                    {"light", {{"reflectance", {0.0, 0.0, 0.0}}, {"emission", {100.0, 100.0, 100.0}}}}}},
                  {"surfaces", surfaces},
                  {"solver", {{"patch_size", patchSize}}}};
  return parseScene(j.dump(), "direct_light_test.json");
}

// The interpolated vertex normal at (u, v) of e, as the adaptive display shades.
dvec3 shadingNormal(const Geometry& g, const Element& e, const std::vector<dvec3>& normals, double u, double v) {
  const double w[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
  const double t[3] = {1 - u - v, u, v};
  dvec3 n(0.0);
  for (uint32_t k = 0; k < e.vertexCount; ++k) n += (e.vertexCount == 3 ? t[k] : w[k]) * normals[e.vertex[k]];
  return glm::normalize(n);
}

// thesis_sphere_torus's sphere (32 x 16 facets) alone under a ceiling light.
Scene loneSphere() {
  return sceneOf(json::array({lightSurface(2.0),
                              {{"name", "sphere"},
                               {"material", "white"},
                               {"sphere", {{"radius", 0.4}, {"segments", {32, 16}}}},
                               {"transform", {{"translate", {0.0, 0.4, 0.0}}}}}}),
                 0.25);
}

// The most a convex faceted sphere's own facets take from its direct light, over 5 x 5 points of
// every element, as a fraction of the largest unoccluded value: shadow rays from the facet (as
// is) or from smoothSurfacePoint. Nothing else is in the scene, so the smooth sphere the
// normals describe blocks nothing: all of it is the facets' doing.
double selfShadowLoss(bool moveToSmoothSurface) {
  const Scene scene = loneSphere();
  const Geometry g = buildGeometry(scene);
  const EmbreeScene embree(g);
  const std::vector<dvec3> normals = vertexNormals(g);
  const DirectLight occluded(scene, g, embree, {16, 0, 1, true}), open(scene, g, embree, {16, 0, 1, false});
  double worst = 0.0, top = 0.0;
  for (const Element& e : g.elements) {
    if (scene.surfaces[e.surface].name != "sphere") continue;
    for (double u = 0.1; u < 1.0; u += 0.2)
      for (double v = 0.1; v < 1.0; v += 0.2) {
        if (e.vertexCount == 3 && u + v > 1.0) continue;
        const dvec3 n = shadingNormal(g, e, normals, u, v), facet = elementPoint(g, e, u, v);
        const dvec3 x = moveToSmoothSurface ? smoothSurfacePoint(g, e, normals, u, v, facet) : facet;
        const double lit = open.irradiance(x, n, e.surface).y;
        top = std::max(top, lit);
        worst = std::max(worst, lit - occluded.irradiance(x, n, e.surface).y);
      }
  }
  return worst / top;
}

TEST(DirectLight, CurvedSurfacesDoNotShadowTheirOwnTerminator) {
  // thesis_sphere_torus's sphere under a ceiling light: from the facets, the points just above
  // the terminator lose up to half their direct light to the neighbouring facets (0.9% of the
  // brightest point's: a ragged band across the sphere); from the smooth surface, none (0.01%
  // allows for a ray grazing a facet edge).
  EXPECT_GT(selfShadowLoss(false), 0.005) << "the facets no longer shadow themselves: the test would not notice";
  EXPECT_LT(selfShadowLoss(true), 1e-4);
}

TEST(DirectLight, TheAdaptiveDisplayShadesCurvedSurfacesFromTheSmoothSurface) {
  // The display of the lone sphere with no indirect light (element values = emission): every
  // vertex of the sphere must hold rho x its unoccluded direct light, from the point and
  // normal the display shades (0.01% of the brightest, as above); shaded from the facets,
  // the vertices just above the terminator lost up to all of theirs.
  const Scene scene = loneSphere();
  const Geometry g = buildGeometry(scene);
  const EmbreeScene embree(g);
  const std::vector<dvec3> normals = vertexNormals(g);
  std::vector<dvec3> elementB(g.elements.size()), none(g.elements.size(), dvec3(0.0));
  for (size_t i = 0; i < g.elements.size(); ++i) elementB[i] = scene.materials[g.elements[i].material].emission;
  AdaptiveDisplayOptions o;
  o.elementSize = scene.solver.element_size;
  o.maxDepth = 1;
  const AdaptiveDisplay d = buildAdaptiveDisplay(scene, g, embree, elementB, none, std::vector<uint8_t>(g.elements.size(), 0), o);
  const DirectLight open(scene, g, embree, {16, 0, 1, false});
  double worst = 0.0, top = 0.0;
  size_t checked = 0;
  for (size_t v = 0; v < d.mesh.points.size(); ++v) {
    const DisplayPoint& p = d.mesh.points[v];
    const Element& e = g.elements[p.element];
    if (scene.surfaces[e.surface].name != "sphere" || e.vertexCount != 4) continue;
    const dvec3 n = shadingNormal(g, e, normals, p.u, p.v);
    const dvec3 x = smoothSurfacePoint(g, e, normals, p.u, p.v, p.position + 1e-4 * (e.centroid - p.position));
    const double want = 0.75 * open.irradiance(x, n, e.surface).y;
    top = std::max(top, want);
    worst = std::max(worst, want - d.radiosity[v].y);
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_LT(worst, 1e-4 * top);
}

TEST(DirectLight, TheDisplayIsTheSameWithTheDirectLightMadeAhead) {
  // The lone sphere (curved quads split whatever the values, flat walls split by the light):
  // the display made with DisplayDirectAhead's points, all of them or however many it made
  // before being stopped, is bit for bit the one made without; and the points made ahead,
  // those of the splits it guesses included, are nearly all those the display shows.
  // And the Cornell box (30 mm elements), whose flat surfaces split only by the light (the
  // blocks' shadows), so that most split cells are the guessed ones; and the Cornell box with
  // the gather at contacts, whose elements there split to the full depth whatever the values.
  Scene cornell = loadScene(std::string(RADIOSITY_SCENES_DIR) + "/cornell_box.json");
  cornell.solver.element_size = 30.0;
  const Scene sphere = loneSphere();
  for (const auto& [scene, reach] : {std::pair{&sphere, 0.0}, {&cornell, 0.0}, {&cornell, 4.0}}) {
  const Geometry g = buildGeometry(*scene);
  const EmbreeScene embree(g);
  std::vector<dvec3> elementB(g.elements.size()), none(g.elements.size(), dvec3(0.0));
  for (size_t i = 0; i < g.elements.size(); ++i) elementB[i] = scene->materials[g.elements[i].material].emission;
  AdaptiveDisplayOptions o;
  o.elementSize = scene->solver.element_size;
  o.penumbraRays = 64;
  o.contactReach = reach;
  const std::vector<uint8_t> hidden(g.elements.size(), 0);
  const AdaptiveDisplay plain = buildAdaptiveDisplay(*scene, g, embree, elementB, none, hidden, o);
  DisplayDirectAhead ahead(*scene, g, embree, hidden, o);
  for (int k = 0; k < 60000 && !ahead.guessed(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(ahead.complete());
  ASSERT_TRUE(ahead.guessed());
  size_t found = 0;
  dvec3 h;
  uint64_t aheadRays = 0;
  for (const DisplayPoint& p : plain.mesh.points) found += ahead.find(p, h, aheadRays);
  const AdaptiveDisplay full = buildAdaptiveDisplay(*scene, g, embree, elementB, none, hidden, o, &ahead);
  DisplayDirectAhead cut(*scene, g, embree, hidden, o);
  cut.stop();
  const AdaptiveDisplay partly = buildAdaptiveDisplay(*scene, g, embree, elementB, none, hidden, o, &cut);
  std::printf("reach %g: display points %zu (%llu evaluations), made ahead %zu\n", reach, plain.mesh.points.size(),
              (unsigned long long)plain.mesh.evaluations, found);
  // The guessed splits' points too: all but a few (here the indirect part is 0, so what differs
  // is only the floor against which the split test measures).
  EXPECT_GT(found, plain.mesh.points.size() * 95 / 100);
  EXPECT_GT(aheadRays, 0u);
  EXPECT_LE(aheadRays, plain.directRays);
  for (const AdaptiveDisplay* d : {&full, &partly}) {
    ASSERT_EQ(d->radiosity.size(), plain.radiosity.size());
    EXPECT_EQ(std::memcmp(d->radiosity.data(), plain.radiosity.data(), plain.radiosity.size() * sizeof(dvec3)), 0);
    // run.json's refinement.direct_rays: the rays of the points shown, wherever they were made.
    EXPECT_EQ(d->directRays, plain.directRays);
  }
  }
}

TEST(DirectLight, SmoothSurfacePointKeepsFlatSurfaces) {
  // A flat polygon's vertex normals are its own: every point stays where it is, bit for bit.
  const Scene scene = sceneOf(json::array({lightSurface(2.0)}), 0.25);
  const Geometry g = buildGeometry(scene);
  const std::vector<dvec3> normals = vertexNormals(g);
  for (const Element& e : g.elements) {
    const dvec3 x = elementPoint(g, e, 0.3, 0.6);
    const dvec3 moved = smoothSurfacePoint(g, e, normals, 0.3, 0.6, x);
    EXPECT_LT(glm::length(moved - x), 1e-15);
  }
}

// The direct light along a line across a penumbra on the floor: a half-plane blocker at y = 1
// (x < 0) between the floor and a 0.5 m emitter at y = 2 (one patch) makes a penumbra from
// x = -0.25 to 0.25. Returns the largest departure of a point from the mean of its two
// neighbours (points 2.5 mm apart), as a fraction of the unshadowed value: the steps that a
// fixed set of shadow-ray targets leaves (one per target's hard shadow), which display cells
// catch here and there as a ragged edge.
double penumbraRoughness(int shadowRays, int penumbraRays) {
  const Scene scene = sceneOf(json::array({lightSurface(2.0),
                                           {{"name", "floor"},
                                            {"material", "white"},
                                            {"polygon", {{-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}}}},
                                           {{"name", "blocker"},
                                            {"material", "white"},
                                            {"polygon", {{-1, 1, -1}, {0, 1, -1}, {0, 1, 1}, {-1, 1, 1}}}}}),
                              0.5);
  const Geometry g = buildGeometry(scene);
  const EmbreeScene embree(g);
  const DirectLight direct(scene, g, embree, {shadowRays, penumbraRays, 1, true});
  uint32_t floor = 0;
  while (scene.surfaces[floor].name != "floor") ++floor;
  std::vector<double> h;
  for (double x = -0.3; x <= 0.3; x += 0.0025) h.push_back(direct.irradiance(dvec3(x, 0.0, 0.1), dvec3(0, 1, 0), floor).y);
  double worst = 0.0;
  for (size_t k = 1; k + 1 < h.size(); ++k) worst = std::max(worst, std::abs(h[k] - 0.5 * (h[k - 1] + h[k + 1])));
  return worst / h.back();
}

TEST(DirectLight, PenumbraRaysSmoothThePenumbra) {
  // 16 targets: steps of 1/16 of the light (6%), a point beside one off by half of it (3%);
  // 256 more where the 16 disagree: steps of 1/256 (0.4%), two at most between neighbouring
  // points here (0.8%); 1.2% allows a third. The smooth penumbra's own second difference at
  // 2.5 mm is about 0.01%.
  EXPECT_GT(penumbraRoughness(16, 0), 0.025) << "16 rays show no steps: the test would not notice";
  EXPECT_LT(penumbraRoughness(16, 256), 0.012);
}

}  // namespace
}  // namespace rad
