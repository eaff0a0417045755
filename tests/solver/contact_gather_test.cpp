// solve/contact_gather.h without a device: a wall standing on a floor whose light changes
// below element size beside it (a contact shadow), as the Cornell box's short block stands.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/raycast_source.h"
#include "mesh/display_mesh.h"
#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/adaptive_display.h"
#include "solve/contact_gather.h"

namespace rad {
namespace {

using glm::dvec3;

constexpr double kL = 1.2, kD = 0.8, kH = 0.4, kS = 0.1;  // floor kL x kD, wall kL x kH, elements kS
constexpr double kShadow = 0.06;  // the floor is dark within this of the wall (below an element), B = 1 beyond
constexpr double kRho = 0.75;

// A floor (y = 0, facing up) and a wall standing on its edge z = 0, facing the floor (+z); with
// `behind` > 0 the floor reaches that far behind the wall, so that its first row of elements
// lies across the wall's foot, as the Cornell box's floor under its blocks.
Scene wallOnFloor(double behind = 0.0) {
  using nlohmann::json;
  const double z0 = -behind;
  json j = {{"materials", {{"white", {{"reflectance", {kRho, kRho, kRho}}}}}},
            {"surfaces",
             {{{"name", "floor"}, {"material", "white"}, {"polygon", {{0, 0, z0}, {0, 0, kD}, {kL, 0, kD}, {kL, 0, z0}}}},
              {{"name", "wall"}, {"material", "white"}, {"polygon", {{0, 0, 0}, {kL, 0, 0}, {kL, kH, 0}, {0, kH, 0}}}}}},
            {"solver", {{"patch_size", 0.4}, {"element_size", kS}}}};
  return parseScene(j.dump(), "wall_on_floor.json");
}

// The floor's light: dark within `shadow` of the wall and behind it, 1 beyond.
double floorB(const dvec3& p, double shadow) { return p.z < shadow ? 0.0 : 1.0; }

// The exact irradiance at x on the wall from the floor's lit part.
double exactH(const dvec3& x, double shadow = kShadow) {
  const std::array<dvec3, 4> lit = {dvec3(0, 0, shadow), dvec3(0, 0, kD), dvec3(kL, 0, kD), dvec3(kL, 0, shadow)};
  return pointToPolygonFactor(x, dvec3(0, 0, 1), lit);
}

struct Case {
  Geometry g;
  std::vector<dvec3> elementB, indirect, vertexIndirect;
  std::vector<uint8_t> hidden;
  DisplayMesh display;
  uint32_t wall = 1;
  double shadow = kShadow;
};

// The element solution an exact element solver would give (each wall element's irradiance at
// its centroid from the floor elements' means, the floor's means of the step), and the display
// the adaptive bake shows of it: the floor's step at display points, the wall's interpolated.
// The floor's means are over its part in front of the wall, as the solve gives a partly hidden
// element its lit part's.
Case makeCase(const Scene& scene, double shadow = kShadow) {
  Case c;
  c.shadow = shadow;
  c.g = buildGeometry(scene);
  const Geometry& g = c.g;
  c.hidden.assign(g.elements.size(), 0);
  c.elementB.assign(g.elements.size(), dvec3(0.0));
  c.indirect.assign(g.elements.size(), dvec3(0.0));
  for (size_t j = 0; j < g.elements.size(); ++j) {  // the floor's means: the lit fraction
    const Element& e = g.elements[j];
    if (e.surface == c.wall) continue;
    const double z0 = std::max({0.0, std::min({g.vertices[e.vertex[0]].z, g.vertices[e.vertex[1]].z, g.vertices[e.vertex[2]].z})}),
                 z1 = std::max({g.vertices[e.vertex[0]].z, g.vertices[e.vertex[1]].z, g.vertices[e.vertex[2]].z});
    c.elementB[j] = dvec3(std::clamp((z1 - shadow) / (z1 - z0), 0.0, 1.0));
  }
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const Element& e = g.elements[i];
    if (e.surface != c.wall) continue;
    for (size_t j = 0; j < g.elements.size(); ++j) {
      const Element& f = g.elements[j];
      if (f.surface == c.wall) continue;
      const std::array<dvec3, 4> poly = {g.vertices[f.vertex[0]], g.vertices[f.vertex[1]], g.vertices[f.vertex[2]],
                                         g.vertices[f.vertex[3]]};
      c.indirect[i] += pointToPolygonFactor(e.centroid, e.normal, poly) * c.elementB[j];
    }
    c.elementB[i] = kRho * c.indirect[i];
  }
  c.vertexIndirect = extrapolateBorders(g, vertexAverage(g, c.indirect), c.hidden);
  DisplayRefineOptions ro;
  ro.maxDepth = 2;
  ro.minDepth.assign(g.elements.size(), 2);
  c.display = refineDisplayMesh(g, ro, [&](std::span<const DisplayPoint> pts, std::span<dvec3> out) {
    for (size_t k = 0; k < pts.size(); ++k) {
      const Element& e = g.elements[pts[k].element];
      if (e.surface != c.wall) {
        out[k] = dvec3(floorB(pts[k].position + 1e-4 * (e.centroid - pts[k].position), shadow));
        continue;
      }
      double w[4];
      cornerWeights(e, pts[k].u, pts[k].v, w);
      out[k] = dvec3(0.0);
      for (uint32_t v = 0; v < e.vertexCount; ++v) out[k] += kRho * w[v] * c.vertexIndirect[e.vertex[v]];
    }
  });
  return c;
}

// The largest error of the wall's display values in its lowest element, away from its ends,
// against the exact rho H(x), as a fraction of the exact value one element up.
double worstAtTheBase(const Case& c) {
  const double scale = kRho * exactH(dvec3(0.5 * kL, kS, 0.0), c.shadow);
  double worst = 0.0;
  for (size_t k = 0; k < c.display.points.size(); ++k) {
    const DisplayPoint& p = c.display.points[k];
    if (c.g.elements[p.element].surface != c.wall || p.position.y > kS || std::abs(p.position.x - 0.5 * kL) > 0.2) continue;
    worst = std::max(worst, std::abs(c.display.values[k].y - kRho * exactH(p.position + dvec3(0, 1e-9, 0), c.shadow)) / scale);
  }
  return worst;
}

TEST(ContactGather, WallBaseFollowsTheFloorsContactShadowBelowElementSize) {
  const Scene scene = wallOnFloor();
  Case c = makeCase(scene);
  const double before = worstAtTheBase(c);
  const ToVertices toVertices = [&](const std::vector<dvec3>& v) {
    return extrapolateBorders(c.g, vertexAverage(c.g, v), c.hidden);
  };
  const ContactGatherStats stats =
      gatherAtContacts(scene, c.g, c.elementB, c.indirect, c.vertexIndirect, c.hidden, toVertices, 4.0 * kS, c.display);
  const double after = worstAtTheBase(c);
  EXPECT_GT(stats.vertices, 0u);
  // Element means put the dark strip's light (0 at the base) at the mean of the floor's first row
  // (40% lit): the base is 0.78 of the scale too bright. Gathered from the display cells the base
  // follows the strip (0.026 for 0 at h = 0, 0.145 for 0.130 at a quarter element); what is left,
  // up to 0.1 of the scale, is the far part's interpolation (-6% at 1.5 elements up, where the
  // window's edge makes it concave) and the display cells' quadrature.
  EXPECT_GT(before, 0.5) << "the case no longer shows the element means' error";
  EXPECT_LT(after, 0.12) << "before " << before;
}

// The same with the floor's row along the wall marked hidden, as the centroid test marks an
// element a block's face crosses with its centroid just under the block: its lit part in front
// of the wall still lights the wall's base up close, so it must shoot in the near field (skipped,
// the Cornell box's short block showed dark dashes where the floor's grid crosses its foot).
TEST(ContactGather, AHiddenElementsLitPartStillLightsTheBase) {
  const Scene scene = wallOnFloor();
  Case c = makeCase(scene);
  size_t marked = 0;
  for (size_t j = 0; j < c.g.elements.size(); ++j)
    if (c.g.elements[j].surface != c.wall && c.g.elements[j].centroid.z < kS) c.hidden[j] = 1, ++marked;
  ASSERT_EQ(marked, 12u);
  const ToVertices toVertices = [&](const std::vector<dvec3>& v) {
    return extrapolateBorders(c.g, vertexAverage(c.g, v), c.hidden);
  };
  gatherAtContacts(scene, c.g, c.elementB, c.indirect, c.vertexIndirect, c.hidden, toVertices, 4.0 * kS, c.display);
  EXPECT_LT(worstAtTheBase(c), 0.12);
}

// What the gather takes away at the centroids (G) is the near light at the display's element
// means, not at the solve's element values: it moves the near light within each element as the
// display has it and leaves the amount to the solve. So a display whose means differ from the
// solve's values (the Cornell box's floor beside the short block: display means a few percent
// above them, which had come into the face's base) gives the same change: here the solve's floor
// values 30% higher change no display value (without the far part's visibility, the only other
// user of the element values); taken in G, they changed it.
TEST(ContactGather, TheNearLightIsMovedWithinElementsNotAddedToThem) {
  const Scene scene = wallOnFloor();
  const Case c = makeCase(scene);
  const ToVertices toVertices = [&](const std::vector<dvec3>& v) {
    return extrapolateBorders(c.g, vertexAverage(c.g, v), c.hidden);
  };
  DisplayMesh asSolved = c.display, brighter = c.display;
  gatherAtContacts(scene, c.g, c.elementB, c.indirect, c.vertexIndirect, c.hidden, toVertices, 4.0 * kS, asSolved);
  std::vector<dvec3> elementB = c.elementB;
  for (size_t j = 0; j < elementB.size(); ++j)
    if (c.g.elements[j].surface != c.wall) elementB[j] *= 1.3;
  gatherAtContacts(scene, c.g, elementB, c.indirect, c.vertexIndirect, c.hidden, toVertices, 4.0 * kS, brighter);
  EXPECT_EQ(asSolved.values, brighter.values);
  EXPECT_NE(asSolved.values, c.display.values);
}

// The wall standing across the floor's first row of elements, the floor lit right up to it: the
// row's parts behind the wall (dark, as a block's inside shows) must not darken its base, and
// the parts in front must light it. A floor element's mean is taken over its part in front of
// the receiving element's plane, a display triangle across the plane shows its corners in front,
// and a triangle counts where any corner lies in front: here the display triangles at the wall's
// foot have their centroids behind it, and taken by centroid they were left out, the base 1.1 of
// the scale too dark (dashes along the Cornell box's blocks' bases, where the floor's grid put
// such triangles at a vertex). What is left (0.08 at the base) is the far part's interpolation,
// as in the edge case above, here where the element solution alone is right (the floor uniform
// up to the wall): the gather pays where the light changes below element size, and costs this
// where it does not.
TEST(ContactGather, AFloorElementTheWallStandsAcrossLightsItsBaseByItsPartInFront) {
  const Scene scene = wallOnFloor(0.42 * kS);
  Case c = makeCase(scene, 0.0);
  size_t across = 0;
  for (const Element& e : c.g.elements) across += e.surface != c.wall && e.centroid.z < 0.5 * kS;
  ASSERT_EQ(across, 12u);  // the row from -0.42 kS to 0.58 kS
  const ToVertices toVertices = [&](const std::vector<dvec3>& v) {
    return extrapolateBorders(c.g, vertexAverage(c.g, v), c.hidden);
  };
  const double before = worstAtTheBase(c);
  gatherAtContacts(scene, c.g, c.elementB, c.indirect, c.vertexIndirect, c.hidden, toVertices, 4.0 * kS, c.display);
  EXPECT_LT(before, 0.01) << "the case no longer has the element solution right at the base";
  EXPECT_LT(worstAtTheBase(c), 0.13);
}

TEST(ContactGather, NoContactNoChange) {
  const Scene scene = wallOnFloor();
  Case c = makeCase(scene);
  const std::vector<dvec3> values = c.display.values;
  const ToVertices toVertices = [&](const std::vector<dvec3>& v) {
    return extrapolateBorders(c.g, vertexAverage(c.g, v), c.hidden);
  };
  gatherAtContacts(scene, c.g, c.elementB, c.indirect, c.vertexIndirect, c.hidden, toVertices, 0.0, c.display);
  EXPECT_EQ(values, c.display.values);
  EXPECT_EQ(contactElements(c.g, c.hidden, 0.0), std::vector<uint8_t>(c.g.elements.size(), 0));
  const std::vector<uint8_t> touching = contactElements(c.g, c.hidden, kS);
  size_t count = 0;  // the floor's and the wall's rows along the edge: 12 elements each
  for (uint8_t t : touching) count += t;
  EXPECT_EQ(count, 24u);
}


// A floor point 0.1 in front of a screen standing across the left half of the floor, with a far
// wall of radiosity 1 behind the screen (0.7 away, beyond the reach): the far part the point
// sees (ContactVisibility's V) is the far wall's right half only, the half the screen does not
// hide, whose exact factor pointToPolygonFactor gives. Cast without the screen in the way it
// would be the whole wall's, twice that.
TEST(ContactGather, TheFarPartIsHiddenByANearOccluder) {
  using nlohmann::json;
  json j = {{"materials", {{"white", {{"reflectance", {kRho, kRho, kRho}}}}}},
            {"surfaces",
             {{{"name", "floor"}, {"material", "white"}, {"polygon", {{0, 0, 0}, {0, 0, kD}, {kL, 0, kD}, {kL, 0, 0}}}},
              {{"name", "far"}, {"material", "white"}, {"polygon", {{0, 0, kD}, {0, 0.6, kD}, {kL, 0.6, kD}, {kL, 0, kD}}}},
              {{"name", "screen"}, {"material", "white"},
               {"polygon", {{0, 0, 0.3}, {0, 0.6, 0.3}, {0.6, 0.6, 0.3}, {0.6, 0, 0.3}}}}}},
            {"solver", {{"patch_size", 0.4}, {"element_size", kS}}}};
  const Scene scene = parseScene(j.dump(), "screen.json");
  const Geometry g = buildGeometry(scene);
  const EmbreeScene embree(g);
  std::vector<dvec3> B(g.elements.size(), dvec3(0.0));
  for (size_t i = 0; i < g.elements.size(); ++i) B[i] = dvec3(g.elements[i].surface == 1 ? 1.0 : 0.0);
  const dvec3 x(0.6, 0.0, 0.1), up(0, 1, 0);
  const std::array<dvec3, 4> right = {dvec3(0.6, 0, kD), dvec3(0.6, 0.6, kD), dvec3(kL, 0.6, kD), dvec3(kL, 0, kD)};
  const std::array<dvec3, 4> whole = {dvec3(0, 0, kD), dvec3(0, 0.6, kD), dvec3(kL, 0.6, kD), dvec3(kL, 0, kD)};
  const double want = pointToPolygonFactor(x, up, right), all = pointToPolygonFactor(x, up, whole);
  ASSERT_GT(all, 1.8 * want) << "the screen hides about half of the far wall's light";
  const double got = farPartAt(scene, g, embree, B, 4 * kS, 4096, x, up).x;
  EXPECT_NEAR(got, want, 0.03 * want) << "whole wall " << all;
}

// A floor point 6 mm in front of a block's face, 3 cm from its corner, under a lit back wall
// (B = 1) behind the block and a side wall (B = 0.5) beside it, both beyond the reach: the block
// hides the back wall but for what shows past its corner. The far part by source
// (farBySourceAt) against a brute-force estimate of the same integral by 512 x 512 cosine
// directions (farPartAt: the reflected radiosity each meets, times 1 - the window); and the
// same in the middle of the face, where the block hides more. A far patch's clusters are each
// seen or not (one shadow ray to a point each, at most one per element), so where the block's
// shadow edge crosses a source what it leaves visible is counted to an element: a 1.2 cm sliver
// of the side wall seen under the face's lower edge (elements 5 cm) is missed, -3 to -5% of the
// far part here with 16 points a patch (every element) or 4; tolerance 7%.
// Deterministic: the same answer bit for bit, twice.
TEST(ContactGather, TheFarPartBySourceSeesPastABlocksCorner) {
  using nlohmann::json;
  const json box = {{0.3, 0.0, 0.2}, {0.3, 0.3, 0.2}, {0.6, 0.3, 0.2}, {0.6, 0.0, 0.2}};  // front face, facing -z
  json j = {{"materials", {{"white", {{"reflectance", {kRho, kRho, kRho}}}}}},
            {"surfaces",
             {{{"name", "floor"}, {"material", "white"}, {"polygon", {{0, 0, 0}, {0, 0, kD}, {kL, 0, kD}, {kL, 0, 0}}}},
              {{"name", "back"}, {"material", "white"}, {"polygon", {{0, 0, kD}, {0, 0.6, kD}, {kL, 0.6, kD}, {kL, 0, kD}}}},
              {{"name", "side"}, {"material", "white"}, {"polygon", {{0, 0, 0}, {0, 0.6, 0}, {0, 0.6, kD}, {0, 0, kD}}}},
              {{"name", "front"}, {"material", "white"}, {"polygon", box}},
              {{"name", "left"}, {"material", "white"}, {"polygon", {{0.3, 0, 0.4}, {0.3, 0.3, 0.4}, {0.3, 0.3, 0.2}, {0.3, 0, 0.2}}}},
              {{"name", "top"}, {"material", "white"}, {"polygon", {{0.3, 0.3, 0.2}, {0.3, 0.3, 0.4}, {0.6, 0.3, 0.4}, {0.6, 0.3, 0.2}}}}}},
            {"solver", {{"patch_size", 0.2}, {"element_size", 0.05}}}};
  const Scene scene = parseScene(j.dump(), "block.json");
  const Geometry g = buildGeometry(scene);
  const EmbreeScene embree(g);
  std::vector<dvec3> B(g.elements.size(), dvec3(0.0));
  for (size_t i = 0; i < g.elements.size(); ++i)
    B[i] = dvec3(g.elements[i].surface == 1 ? 1.0 : g.elements[i].surface == 2 ? 0.5 : 0.0);
  const double reach = 0.2;
  const dvec3 up(0, 1, 0);
  for (const dvec3& x : {dvec3(0.33, 0.0, 0.194), dvec3(0.45, 0.0, 0.194)}) {
    const double want = farPartAt(scene, g, embree, B, reach, 512 * 512, x, up).x;
    const double all = farBySourceAt(scene, g, embree, B, reach, 16, x, up).x;
    EXPECT_NEAR(all, want, 0.07 * want) << "x = " << x.x << ", every element a point";
    const double four = farBySourceAt(scene, g, embree, B, reach, 4, x, up).x;
    EXPECT_NEAR(four, want, 0.07 * want) << "x = " << x.x << ", 4 points a patch";
    EXPECT_EQ(four, farBySourceAt(scene, g, embree, B, reach, 4, x, up).x) << "deterministic";
  }
  // Past the corner the back wall shows: the point near it sees more of the far part.
  EXPECT_GT(farBySourceAt(scene, g, embree, B, reach, 16, dvec3(0.33, 0, 0.194), up).x,
            1.5 * farBySourceAt(scene, g, embree, B, reach, 16, dvec3(0.45, 0, 0.194), up).x);
}

}  // namespace
}  // namespace rad
