// Lights (point, spot, directional: scene "lights"): parsing, and the ray-cast irradiance
// (formfactor/light_irradiance.h) against closed forms. CPU only (Embree). Each test states
// the physics and its tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

#include "base/error.h"
#include "formfactor/embree_scene.h"
#include "formfactor/light_irradiance.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

using namespace rad;

namespace {

constexpr double kPi = std::numbers::pi;

// A unit square at z = 0 facing +z, centred on the origin, elements of `element` size, with
// the given lights and extra surfaces.
std::string squareScene(const std::string& lights, const std::string& extra = "", double element = 1.0 / 32) {
  return R"({"materials": {"m": {"reflectance": [0.5, 0.5, 0.5]}},
    "surfaces": [{"name": "floor", "material": "m",
                  "polygon": [[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]]})" +
         extra + R"(],
    "lights": [)" + lights + R"(],
    "solver": {"patch_size": 0.25, "element_size": )" + std::to_string(element) + "}}";
}

struct Lit {
  Scene scene;
  Geometry geo;
  std::unique_ptr<EmbreeScene> embree;
  std::vector<glm::dvec3> E;  // per element
};

Lit bakeLights(const std::string& json) {
  Lit l;
  l.scene = parseScene(json, "lights.json");
  l.geo = buildGeometry(l.scene);
  l.embree = std::make_unique<EmbreeScene>(l.geo);
  l.E = LightIrradiance(l.scene, l.geo, *l.embree).perElement();
  return l;
}

// Area-weighted mean of channel 0 over the elements of surface 0.
double meanOnFloor(const Lit& l) {
  double sum = 0.0, area = 0.0;
  for (size_t i = 0; i < l.geo.elements.size(); ++i)
    if (l.geo.elements[i].surface == 0) sum += l.E[i].x * l.geo.elements[i].area, area += l.geo.elements[i].area;
  return sum / area;
}

}  // namespace

TEST(Lights, ParsesEveryTypeWithDefaultsAndNormalisedDirection) {
  Scene s = parseScene(squareScene(R"({"type": "point", "position": [0, 0, 1], "power": [1, 2, 3]},
      {"type": "spot", "name": "key", "position": [0, 0, 1], "direction": [0, 0, -2], "power": [1, 1, 1]},
      {"type": "directional", "direction": [0, 3, -4], "irradiance": [5, 5, 5]})"),
                       "x.json");
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].type, LightType::Point);
  EXPECT_EQ(s.lights[0].name, "light 0");
  EXPECT_EQ(s.lights[0].power, glm::dvec3(1, 2, 3));
  EXPECT_EQ(s.lights[1].name, "key");
  EXPECT_EQ(s.lights[1].direction, glm::dvec3(0, 0, -1));
  EXPECT_EQ(s.lights[1].cone_angle_deg, 45.0);
  EXPECT_NEAR(s.lights[2].direction.y, 0.6, 1e-15);
  EXPECT_EQ(s.lights[2].jsonPath, "/lights/2");
  EXPECT_EQ(settingsJson(s)["lights"][2]["type"], "directional");
}

TEST(Lights, ErrorsNameTheJsonPathAndWhatWasExpected) {
  auto error = [](const std::string& lights) {
    try {
      parseScene(squareScene(lights), "x.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(R"({"type": "point", "power": [1, 1, 1]})").find("x.json: /lights/0: a point light needs the key 'position'"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "point", "position": [0, 0, 1], "power": [1, 1, 1], "direction": [0, 0, 1]})")
                .find("/lights/0/direction: key 'direction' does not apply to a point light"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "lamp"})").find("/lights/0/type: expected one of 'point', 'spot', 'directional'"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "directional", "direction": [0, 0, 0], "irradiance": [1, 1, 1]})")
                .find("/lights/0/direction: expected a non-zero direction"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "point", "position": [0, 0, 1], "power": [-1, 1, 1]})").find("/lights/0/power/0"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "power": [1, 1, 1],
                      "cone_angle_deg": 10, "falloff_angle_deg": 20})")
                .find("/lights/0/falloff_angle_deg: falloff_angle_deg 20 must not exceed cone_angle_deg 10"),
            std::string::npos);
  // No type: a point light, which needs its power.
  EXPECT_NE(error(R"({"position": [0, 0, 1]})").find("/lights/0: a point light needs the key 'power'"), std::string::npos);
}

TEST(Lights, PointLightOverAUnitSquareGivesISolidAngleOverArea) {
  // Mean irradiance over a square of side a, a point light of intensity I at height h above
  // its centre: I Omega / a^2, Omega = 4 asin(a^2 / (a^2 + 4 h^2)) (the rectangle's solid
  // angle). Midpoint quadrature on 1/32 elements x 4 x 4 points: well within 1%.
  for (double h : {0.25, 1.0, 3.0}) {
    const double power = 4 * kPi;  // I = 1 W/sr
    Lit l = bakeLights(squareScene(R"({"type": "point", "position": [0, 0, )" + std::to_string(h) +
                                   R"(], "power": [12.566370614359172, 1, 1]})"));
    const double omega = 4.0 * std::asin(1.0 / (1.0 + 4.0 * h * h));
    EXPECT_NEAR(meanOnFloor(l), power / (4 * kPi) * omega, 0.01 * omega) << "h " << h;
  }
}

TEST(Lights, PointLightFallsOffAsInverseSquareTimesCosine) {
  // Along the floor at distance r from the foot of a light at height h: E(r) / E(0) =
  // (h / sqrt(h^2 + r^2))^3 (1/d^2 and cos theta). Element means against the formula at their
  // centroids: within 1% (the curvature over an element of 1/32 at h = 0.5).
  const double h = 0.5;
  Lit l = bakeLights(squareScene(R"({"type": "point", "position": [0, 0, 0.5], "power": [1, 1, 1]})"));
  const double I = 1.0 / (4 * kPi);
  int checked = 0;
  for (size_t i = 0; i < l.geo.elements.size(); ++i) {
    const glm::dvec3 c = l.geo.elements[i].centroid;
    const double d2 = h * h + c.x * c.x + c.y * c.y;
    const double expected = I * h / (d2 * std::sqrt(d2));
    EXPECT_NEAR(l.E[i].x, expected, 0.01 * expected) << "at " << c.x << ", " << c.y;
    ++checked;
  }
  EXPECT_EQ(checked, 32 * 32);
}

TEST(Lights, SpotConeEdgeIsWhereItsAnglesPutIt) {
  // A spot at height 1 pointing down, cone 30 degrees, falloff 10: the intensity is the point
  // light's inside 20 degrees, 0 outside 30, and falls monotonically between.
  Scene s = parseScene(squareScene(R"({"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1],
      "power": [1, 1, 1], "cone_angle_deg": 30, "falloff_angle_deg": 10},
      {"type": "point", "position": [0, 0, 1], "power": [1, 1, 1]})"),
                       "x.json");
  Geometry g = buildGeometry(s);
  EmbreeScene embree(g);
  Scene spotOnly = s, pointOnly = s;
  spotOnly.lights.pop_back();
  pointOnly.lights.erase(pointOnly.lights.begin());
  LightIrradiance spot(spotOnly, g, embree), point(pointOnly, g, embree);
  const glm::dvec3 up(0, 0, 1);
  auto at = [](double deg) { return glm::dvec3(std::tan(deg * kPi / 180.0), 0, 0); };
  for (double deg : {0.0, 10.0, 19.9}) EXPECT_NEAR(spot.at(at(deg), up).x, point.at(at(deg), up).x, 1e-12) << deg;
  for (double deg : {30.1, 35.0, 40.0}) EXPECT_EQ(spot.at(at(deg), up).x, 0.0) << deg;
  double last = 1.0;
  for (double deg = 20.0; deg <= 30.0; deg += 0.5) {
    const double ratio = spot.at(at(deg), up).x / point.at(at(deg), up).x;
    EXPECT_LE(ratio, last + 1e-12) << deg;
    last = ratio;
  }
  EXPECT_LT(last, 1e-6);
  // Elements wholly outside the cone's footprint (radius tan 30 = 0.577) get nothing.
  std::vector<glm::dvec3> E = spot.perElement();
  for (size_t i = 0; i < g.elements.size(); ++i) {
    const glm::dvec3 c = g.elements[i].centroid;
    if (std::hypot(c.x, c.y) > std::tan(kPi / 6) + 0.05) EXPECT_EQ(E[i].x, 0.0);
  }
}

TEST(Lights, DirectionalLightGivesECosThetaAndAShadowWithTheOccludersOutline) {
  // Irradiance E_0 = 2 at 45 degrees from the normal: E_0 cos 45 = sqrt 2 on every unshadowed
  // element, exactly (one shadow ray per point, nothing curved). A 0.25-square plate at height
  // 0.25, facing up, casts its outline shifted by 0.25 tan 45 along +x: elements whose centre
  // is more than one element (1/32) inside the outline get 0, more than one outside sqrt 2.
  const std::string plate = R"(, {"name": "plate", "material": "m",
      "polygon": [[-0.125, -0.125, 0.25], [0.125, -0.125, 0.25], [0.125, 0.125, 0.25], [-0.125, 0.125, 0.25]]})";
  const double s45 = std::sqrt(0.5), lit = std::sqrt(2.0);
  Lit l = bakeLights(squareScene(R"({"type": "directional", "direction": [)" + std::to_string(s45) + ", 0, " +
                                     std::to_string(-s45) + R"(], "irradiance": [2, 2, 2]})",
                                 plate));
  const double shift = 0.25, h = 1.0 / 32;
  int inside = 0, outside = 0;
  for (size_t i = 0; i < l.geo.elements.size(); ++i) {
    if (l.geo.elements[i].surface != 0) continue;
    const glm::dvec3 c = l.geo.elements[i].centroid;
    // Distance outside the shadow square (negative inside), in the max norm.
    const double d = std::max(std::abs(c.x - shift), std::abs(c.y)) - 0.125;
    if (d < -h) {
      EXPECT_EQ(l.E[i].x, 0.0) << c.x << ", " << c.y;
      ++inside;
    }
    if (d > h) {
      EXPECT_NEAR(l.E[i].x, lit, 1e-5) << c.x << ", " << c.y;
      ++outside;
    }
  }
  EXPECT_GE(inside, 36);  // (0.25 - 2/32)^2 / (1/32)^2 = 36 elements wholly in the umbra
  EXPECT_GT(outside, 800);
  // The plate's top: lit, at E_0 cos 45.
  for (size_t i = 0; i < l.geo.elements.size(); ++i)
    if (l.geo.elements[i].surface == 1) EXPECT_NEAR(l.E[i].x, lit, 1e-5);
}
