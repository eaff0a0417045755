// raster/light_source.h on the default device (lavapipe in CI): the lights' first shots
// through item buffers against closed forms and against the ray-cast first shot
// (formfactor/light_irradiance.h). Each test states the physics and the tolerance it allows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/hemicube.h"
#include "formfactor/light_irradiance.h"
#include "light_source.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

#include "raster/raster_device.h"
#include "test_support.h"

using namespace rad;

namespace {

constexpr double kPi = std::numbers::pi;

// A unit square at z = 0 facing +z, centred on the origin (or `floor` instead), elements of
// `element` size, with the given lights and extra surfaces.
std::string floorScene(const std::string& lights, const std::string& extra = "", double element = 1.0 / 32,
                       const std::string& floor = "[[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]]") {
  return R"({"materials": {"m": {"reflectance": [0.5, 0.5, 0.5]}},
    "surfaces": [{"name": "floor", "material": "m", "polygon": )" + floor + "}" + extra + R"(],
    "lights": [)" + lights + R"(],
    "solver": {"patch_size": 0.25, "element_size": )" + std::to_string(element) + "}}";
}

struct Shot {
  Scene scene;
  Geometry geo;
  std::vector<glm::dvec3> raster, raycast;  // per element
  std::vector<uint32_t> items;              // the last light's item buffers
  double texel = 0.0;                       // the last light's orthographic texel
};

Shot shoot(const std::string& json, uint32_t R = 512) {
  Shot s;
  s.scene = parseScene(json, "lights.json");
  s.geo = buildGeometry(s.scene);
  LightRasterOptions o;
  o.resolution = R;
  o.keepItems = true;
  LightRaster raster(device(), s.geo, o);
  s.raster = raster.perElement(s.scene.lights);
  s.items = raster.lastItems();
  s.texel = lightViews(s.scene.lights.back(), s.geo, R, 0.0).texel;
  EmbreeScene embree(s.geo);
  s.raycast = LightIrradiance(s.scene, s.geo, embree).perElement();
  return s;
}

// Area-weighted mean of channel 0 over the elements of surface 0.
double meanOnFloor(const Shot& s, const std::vector<glm::dvec3>& E) {
  double sum = 0.0, area = 0.0;
  for (size_t i = 0; i < s.geo.elements.size(); ++i)
    if (s.geo.elements[i].surface == 0) sum += E[i].x * s.geo.elements[i].area, area += s.geo.elements[i].area;
  return sum / area;
}

std::string num(double v) { return std::to_string(v); }

}  // namespace

TEST(LightRaster, CubePixelsSumToTheSphereAndWeightsToThePower) {
  // The exact pixel solid angles of six faces sum to 4 pi; the fixed-point weights to 2^40
  // within half a unit per pixel.
  const uint32_t R = 64;
  double omega = 0.0;
  for (uint32_t r = 0; r < R; ++r)
    for (uint32_t c = 0; c < R; ++c) omega += 6.0 * cubePixelSolidAngle(R, c, r);
  EXPECT_NEAR(omega, 4.0 * kPi, 1e-12);
  const std::vector<double> face = cubeFaceSolidAngles(R);
  for (uint32_t r = 0; r < R; ++r)
    for (uint32_t c = 0; c < R; ++c) EXPECT_NEAR(face[r * R + c], cubePixelSolidAngle(R, c, r), 1e-15);
  Scene s = parseScene(floorScene(R"({"type": "point", "position": [0, 0, 1], "power": [1, 1, 1]})"), "x.json");
  Geometry g = buildGeometry(s);
  LightViews lv = lightViews(s.lights[0], g, R, 1e-6);
  uint64_t sum = 0;
  for (uint64_t w : lv.weights) sum += w;
  EXPECT_LE(std::abs(double(sum) - kFixedPointOne), 0.5 * lv.weights.size());
}

TEST(LightRaster, PointLightOverAUnitSquareGivesISolidAngleOverArea) {
  // Mean irradiance over a unit square with a point light of intensity I at height h above its
  // centre: I Omega / 1, Omega = 4 asin(1 / (1 + 4 h^2)). The square's outline cuts cube pixels,
  // an error of up to 2 / (pixels across the square): within 1% where the square spans at least
  // 200 pixels (R = 1024 at h = 3; at R = 512 it spans 85 and is 1.5% off).
  for (double h : {0.25, 1.0, 3.0}) {
    Shot s = shoot(floorScene(R"({"type": "point", "position": [0, 0, )" + num(h) + R"(], "power": [12.566370614359172, 1, 1]})"),
                   h > 2 ? 1024 : 512);
    const double omega = 4.0 * std::asin(1.0 / (1.0 + 4.0 * h * h));
    const double mean = meanOnFloor(s, s.raster);
    EXPECT_NEAR(mean, omega, 0.01 * omega) << "h " << h;
    std::printf("h %.2f: raster mean E %.6f, closed form %.6f (%+.3f%%)\n", h, mean, omega, 100 * (mean / omega - 1));
  }
}

TEST(LightRaster, PointLightMatchesTheRayCastFalloffAlongAFloor) {
  // A 4 x 1 floor, the light at height 0.5 above one end: per element E falls as cos / d^2
  // over a factor of ~500. An element covering N cube pixels has its outline quantised to
  // pixels, an error of at most about 2 / sqrt(N) (half a pixel along a perimeter of
  // 4 sqrt(N)) for a square outline, 3 / sqrt(N) allowing for the elongated outlines of far
  // elements seen at grazing angles; N is counted in a face centre's (largest) pixels.
  // Raster against the ray-cast mean (4 x 4 points: within 1% of the element mean) within that
  // plus 1% on every element; and the floor's total within 0.2% (the outline errors of
  // neighbouring elements cancel).
  Shot s = shoot(floorScene(R"({"type": "point", "position": [-1.75, 0, 0.5], "power": [1, 1, 1]})", "", 1.0 / 8,
                            "[[-2, -0.5, 0], [2, -0.5, 0], [2, 0.5, 0], [-2, 0.5, 0]]"));
  const double I = 1.0 / (4 * kPi), pixel = std::pow(2.0 / 512, 2);
  double worst = 0.0;
  for (size_t i = 0; i < s.geo.elements.size(); ++i) {
    const double N = s.raycast[i].x * s.geo.elements[i].area / I / pixel;
    const double bound = 3.0 / std::sqrt(N) + 0.01;
    EXPECT_NEAR(s.raster[i].x, s.raycast[i].x, bound * s.raycast[i].x) << "element " << i << ", " << N << " pixels";
    worst = std::max(worst, std::abs(s.raster[i].x / s.raycast[i].x - 1) / bound);
  }
  EXPECT_NEAR(meanOnFloor(s, s.raster), meanOnFloor(s, s.raycast), 0.002 * meanOnFloor(s, s.raycast));
  std::printf("falloff: %zu elements, worst |raster/raycast - 1| = %.2f of its bound; floor mean %+.3f%%\n",
              s.geo.elements.size(), worst, 100 * (meanOnFloor(s, s.raster) / meanOnFloor(s, s.raycast) - 1));
}

TEST(LightRaster, PointLightInAClosedBoxDeliversItsPower) {
  // Every direction from inside a closed box meets a wall's front: sum_j E_j A_j = the power,
  // per channel, within 0.5% (fixed-point rounding and skirt pixels only).
  Scene scene = loadScene(testing_support::scenePath("closed_box.json"));
  Geometry geo = buildGeometry(scene);
  Light l;
  l.position = {0.3, 0.6, 0.45};
  l.power = {1.0, 2.0, 3.0};
  LightRaster raster(device(), geo, {});
  std::vector<glm::dvec3> E = raster.perElement(std::span<const Light>(&l, 1));
  glm::dvec3 received(0.0);
  for (size_t i = 0; i < E.size(); ++i) received += E[i] * geo.elements[i].area;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(received[c], l.power[c], 0.005 * l.power[c]) << "channel " << c;
  std::printf("closed box: received %.6f of power 1 (%+.4f%%)\n", received.x, 100 * (received.x - 1));
}

TEST(LightRaster, SpotConeEdgeIsWhereItsAnglesPutIt) {
  // A spot at height 1, cone 30 degrees, falloff 10, over a 3 x 3 floor, pointing straight down
  // and tilted (an asymmetric footprint: a mirrored cube face would move it). Elements wholly
  // outside the 30-degree cone (by their angular radius seen from the light, plus a cube pixel)
  // get nothing; elements wholly inside 20 degrees get the point light's E (the ray-cast one,
  // within 2%); between, the profile falls steeply, so the raster stays within 5% plus the
  // outline bound 3 / sqrt(N) (PointLightMatchesTheRayCastFalloffAlongAFloor) of the ray cast
  // where the ray cast gives more than 10% of the point light.
  for (const glm::dvec3 axis : {glm::dvec3(0, 0, -1), glm::normalize(glm::dvec3(0.5, 0.3, -1))}) {
    Shot s = shoot(floorScene(R"({"type": "spot", "position": [0, 0, 1], "direction": [)" + num(axis.x) + ", " +
                                  num(axis.y) + ", " + num(axis.z) +
                                  R"(], "power": [1, 1, 1], "cone_angle_deg": 30, "falloff_angle_deg": 10})",
                              "", 1.0 / 16, "[[-1.5, -1.5, 0], [1.5, -1.5, 0], [1.5, 1.5, 0], [-1.5, 1.5, 0]]"));
    const double half = std::sqrt(0.5) / 16;  // an element's centre to its corners
    int outside = 0, inside = 0;
    for (size_t i = 0; i < s.geo.elements.size(); ++i) {
      const glm::dvec3 c = s.geo.elements[i].centroid, w = c - glm::dvec3(0, 0, 1);
      const double d = glm::length(w), d2 = d * d;
      const double angle = std::acos(glm::dot(w / d, axis)), radius = half / d;
      const double pointE = 1.0 / (4 * kPi) / d2 / d;  // cos theta_r = 1 / d
      if (angle - radius > kPi / 6 + 2.0 / 512) {
        EXPECT_EQ(s.raster[i].x, 0.0) << c.x << ", " << c.y;
        ++outside;
      } else if (angle + radius < kPi / 9) {
        EXPECT_NEAR(s.raster[i].x, s.raycast[i].x, 0.02 * s.raycast[i].x) << c.x << ", " << c.y;
        EXPECT_NEAR(s.raster[i].x, pointE, 0.02 * pointE);
        ++inside;
      } else if (s.raycast[i].x > 0.1 * pointE) {
        const double N = s.geo.elements[i].area / d2 / d / std::pow(2.0 / 512, 2);  // its cube pixels
        EXPECT_NEAR(s.raster[i].x, s.raycast[i].x, (0.05 + 3.0 / std::sqrt(N)) * s.raycast[i].x) << c.x << ", " << c.y;
      }
    }
    EXPECT_GT(outside, 1500);
    EXPECT_GT(inside, 60);  // straight down: pi (tan 20 - half)^2 / (1/16)^2 = 82
  }
}

TEST(LightRaster, DirectionalLightAtThetaGivesECosTheta) {
  // E_0 = 2 at theta from the normal on an unoccluded square: the mean is E_0 cos theta within
  // 0.5% (the square's outline in texels). An element of a x b texels (a = 1/32 cos theta over
  // the texel, b = 1/32 over it) counts its texel centres, off by at most a row and a column:
  // within 1/a + 1/b of E_0 cos theta.
  for (double deg : {0.0, 30.0, 60.0}) {
    const double t = deg * kPi / 180.0;
    Shot s = shoot(floorScene(R"({"type": "directional", "direction": [)" + num(std::sin(t)) + ", 0, " +
                              num(-std::cos(t)) + R"(], "irradiance": [2, 2, 2]})"));
    const double expected = 2.0 * std::cos(t);
    EXPECT_NEAR(meanOnFloor(s, s.raster), expected, 0.005 * expected) << deg;
    const double a = std::cos(t) / 32 / s.texel, b = 1.0 / 32 / s.texel;
    double worst = 0.0;
    for (size_t i = 0; i < s.geo.elements.size(); ++i) {
      EXPECT_NEAR(s.raster[i].x, expected, (1 / a + 1 / b) * expected) << deg << " element " << i;
      worst = std::max(worst, std::abs(s.raster[i].x / expected - 1));
    }
    std::printf("directional %.0f deg: mean %.5f (E0 cos %.5f), worst element %.2f%% (bound %.2f%%)\n", deg,
                meanOnFloor(s, s.raster), expected, 100 * worst, 100 * (1 / a + 1 / b));
  }
}

TEST(LightRaster, DirectionalShadowHasTheOccludersOutlineWithinOneTexel) {
  // A 0.25-square plate at height 0.25 over the unit floor, the light at 45 degrees, a coarse
  // 32 x 32 view (texel ~0.035). Each pixel shows the plate where its centre's ray meets the
  // plate more than one texel inside its outline, and the floor where it passes more than one
  // texel outside; and the floor's shadowed area is the plate's projection, 1/16, within its
  // perimeter x half a texel (on the floor: texel / cos 45 along x).
  const std::string plate = R"(, {"name": "plate", "material": "m",
      "polygon": [[-0.125, -0.125, 0.25], [0.125, -0.125, 0.25], [0.125, 0.125, 0.25], [-0.125, 0.125, 0.25]]})";
  const double s45 = std::sqrt(0.5);
  const uint32_t R = 32;
  Shot s = shoot(floorScene(R"({"type": "directional", "direction": [)" + num(s45) + ", 0, " + num(-s45) +
                                R"(], "irradiance": [2, 2, 2]})",
                            plate),
                 R);
  const LightViews lv = lightViews(s.scene.lights[0], s.geo, R, 0.0);
  const glm::dvec3 X(lv.views[0].x), Y(lv.views[0].y), F(lv.views[0].w), eye(lv.views[0].eyeNear);
  const double half = 1.0 / glm::length(X);
  int plateChecked = 0, floorChecked = 0;
  for (uint32_t row = 0; row < R; ++row)
    for (uint32_t col = 0; col < R; ++col) {
      const double u = (-1.0 + (2.0 * col + 1.0) / R) * half, v = (-1.0 + (2.0 * row + 1.0) / R) * half;
      const glm::dvec3 o = eye + u * glm::normalize(X) + v * glm::normalize(Y);
      const glm::dvec3 hit = o + F * ((0.25 - o.z) / F.z);  // where the ray meets the plate's plane
      // Distance inside the plate's outline (max norm, in the plane), in texels as the view sees
      // them: x is foreshortened by cos 45.
      const double inX = (0.125 - std::abs(hit.x)) * s45, inY = 0.125 - std::abs(hit.y);
      const double inside = std::min(inX, inY) / s.texel;
      const uint32_t id = s.items[size_t(row) * R + col];
      const bool onPlate = id != kNoElement && s.geo.elements[id].surface == 1;
      if (inside > 1.0) {
        EXPECT_TRUE(onPlate) << col << ", " << row;
        ++plateChecked;
      }
      if (inside < -1.0) {
        EXPECT_FALSE(onPlate) << col << ", " << row;
        ++floorChecked;
      }
    }
  EXPECT_GT(plateChecked, 4);
  EXPECT_GT(floorChecked, 500);
  // The shadow's area: what the floor receives without the plate less what it receives with
  // it (the floor's own outline in texels cancels), over E_0 cos 45.
  Shot bare = shoot(floorScene(R"({"type": "directional", "direction": [)" + num(s45) + ", 0, " + num(-s45) +
                               R"(], "irradiance": [2, 2, 2]})"),
                    R);
  auto floorPower = [](const Shot& x) {
    double p = 0.0;
    for (size_t i = 0; i < x.geo.elements.size(); ++i)
      if (x.geo.elements[i].surface == 0) p += x.raster[i].x * x.geo.elements[i].area;
    return p;
  };
  const double shadow = (floorPower(bare) - floorPower(s)) / (2.0 * s45);
  EXPECT_NEAR(shadow, 1.0 / 16, 4 * 0.25 * 0.5 * s.texel / s45);
  std::printf("shadow area %.5f (plate's projection 0.0625), texel %.4f\n", shadow, s.texel);
}
