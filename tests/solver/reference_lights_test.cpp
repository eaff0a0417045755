// The reference path tracer (solver/reference/) with the scene's lights (point, spot,
// directional), reached by next-event estimation only, against closed forms on a diffuse floor,
// and against the solver (the lights' ray-cast first shot and progressive shooting) in a closed
// box. CPU only (Embree). Each case runs in about a second on two cores.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/light_irradiance.h"
#include "formfactor/raycast_source.h"
#include "mesh/geometry.h"
#include "reference/path_tracer.h"
#include "scene/scene.h"
#include "solve/progressive.h"
#include "unit_room.h"

using namespace rad;
using glm::dvec3;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRho = 0.5;

nlohmann::json cameraJson(dvec3 pos, dvec3 at, dvec3 up, double fov, int w, int h) {
  return {{"position", {pos.x, pos.y, pos.z}}, {"look_at", {at.x, at.y, at.z}}, {"up", {up.x, up.y, up.z}},
          {"fov_y_deg", fov},                  {"width", w},                     {"height", h}};
}

// A 20 x 20 floor at y = 0 facing up (rho 0.5), nothing else but `extra` surfaces, lit by
// `light`, seen from above by a 16 x 12 camera at height 0.5. The floor cannot see itself, so
// with no extra surface its radiance is rho E / pi: the direct light alone.
Scene floorScene(const nlohmann::json& light, const nlohmann::json& extra = nlohmann::json::array()) {
  nlohmann::json j;
  j["materials"] = {{"floor", {{"reflectance", {kRho, kRho, kRho}}}}};
  j["surfaces"] = {{{"name", "floor"}, {"material", "floor"},
                    {"polygon", {{-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}}}}};
  for (const auto& s : extra) j["surfaces"].push_back(s);
  j["lights"] = {light};
  j["camera"] = cameraJson({0.1, 0.5, 0.0}, {0.1, 0.0, 0.0}, {0, 0, 1}, 90.0, 16, 12);
  return parseScene(j.dump(), "floor.json");
}

// Pixel (x, y)'s box filter of f over the floor points its footprint sees, on a q x q grid (the
// midpoint rule's error is far below the noise), and the same at the footprint's corners.
struct Footprint {
  double mean = 0.0, lo = INFINITY, hi = -INFINITY;
};
Footprint footprint(const Camera& cam, int x, int y, const std::function<double(const dvec3&)>& f, int q = 6) {
  const dvec3 fwd = glm::normalize(cam.look_at - cam.position), right = glm::normalize(glm::cross(fwd, cam.up));
  const dvec3 down = -glm::cross(right, fwd);
  const double tanY = std::tan(cam.fov_y_deg * kPi / 360), tanX = tanY * cam.width / cam.height;
  auto onFloor = [&](double px, double py) {
    const double a = 2.0 * px / cam.width - 1, b = 2.0 * py / cam.height - 1;
    const dvec3 d = fwd + a * tanX * right + b * tanY * down;
    return cam.position + d * (-cam.position.y / d.y);
  };
  Footprint fp;
  for (int sy = 0; sy < q; ++sy)
    for (int sx = 0; sx < q; ++sx) fp.mean += f(onFloor(x + (sx + 0.5) / q, y + (sy + 0.5) / q)) / (q * q);
  for (int cy = 0; cy <= 1; ++cy)
    for (int cx = 0; cx <= 1; ++cx) {
      const double v = f(onFloor(x + cx, y + cy));
      fp.lo = std::min(fp.lo, v), fp.hi = std::max(fp.hi, v);
    }
  return fp;
}

// Every pixel within 5 standard errors of its expected value (channel 0), and no bias: the
// mean z-score over the 192 pixels within 0.5 of 0 (its own sigma is about 0.07). 5 sigma, not
// 3: 192 pixels, and the standard error is estimated from the same samples.
void expectPixels(const ReferenceImage& img, const std::function<double(int, int)>& expected) {
  const int W = img.radiance.width, H = img.radiance.height;
  size_t bad = 0;
  double sumZ = 0.0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const double L = img.radiance.rgb[3 * i], se = img.stdError.rgb[3 * i], e = expected(x, y);
      ASSERT_GT(se, 0.0) << "pixel (" << x << ", " << y << ")";
      sumZ += (L - e) / se;
      if (std::abs(L - e) > 5 * se && bad++ < 5)
        ADD_FAILURE() << "pixel (" << x << ", " << y << "): L " << L << ", expected " << e << " +- 5 x " << se;
    }
  EXPECT_EQ(bad, 0u);
  EXPECT_NEAR(sumZ / (W * H), 0.0, 0.5);
}

// Point light of power P at height h over the floor: I = P / (4 pi), E = I cos / r^2 with
// cos = h / r, L = rho E / pi (docs/scene-format.md's units, formfactor/light_irradiance.h).
TEST(ReferenceLights, PointLightOverAFloorGivesRhoICosOverR2Pi) {
  const dvec3 light(0.3, 1.0, -0.2);
  const double P = 20.0;
  Scene scene = floorScene({{"type", "point"}, {"position", {light.x, light.y, light.z}}, {"power", {P, P, P}}});
  ReferenceOptions o;
  o.spp = 64;
  const ReferenceImage img = renderReference(scene, o);
  auto L = [&](const dvec3& p) {
    const dvec3 w = light - p;
    const double r2 = glm::dot(w, w);
    return kRho / kPi * P / (4 * kPi) * (w.y / std::sqrt(r2)) / r2;
  };
  expectPixels(img, [&](int x, int y) { return footprint(*scene.camera, x, y, L).mean; });
}

// A directional light at 60 degrees from the floor's normal gives E = E_0 cos 60 everywhere,
// L = rho E_0 / (2 pi) exactly (no noise at all), and a plate at height 1 (facing up: the floor
// sees its black back, so nothing reflects onto the floor) casts its outline along the light:
// pixels whose whole footprint is in the shadow are black, those wholly out of it exact.
TEST(ReferenceLights, DirectionalLightGivesECosThetaAndASharpShadow) {
  const double E0 = 3.0, theta = 60.0 * kPi / 180.0;
  const dvec3 dir = glm::normalize(dvec3(std::sin(theta), -std::cos(theta), 0.0));
  const nlohmann::json plate = {{"name", "plate"}, {"material", "floor"},
                                {"polygon", {{-1.9, 1, -0.3}, {-1.9, 1, 0.3}, {-1.5, 1, 0.3}, {-1.5, 1, -0.3}}}};
  Scene scene = floorScene({{"type", "directional"}, {"direction", {dir.x, dir.y, dir.z}}, {"irradiance", {E0, E0, E0}}},
                           nlohmann::json::array({plate}));
  ReferenceOptions o;
  o.spp = 16;
  const ReferenceImage img = renderReference(scene, o);
  // A floor point is in the shadow when the way to the sun crosses y = 1 inside the plate.
  auto lit = [&](const dvec3& p) {
    const dvec3 q = p - dir * (1.0 / -dir.y);
    return (q.x > -1.9 && q.x < -1.5 && q.z > -0.3 && q.z < 0.3) ? 0.0 : 1.0;
  };
  const double Llit = kRho * E0 * std::cos(theta) / kPi;
  int shadowed = 0, open = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) {
      const Footprint fp = footprint(*scene.camera, x, y, lit);
      const float L = img.radiance.rgb[3 * (size_t(y) * 16 + x)];
      if (fp.hi == 0.0) {
        EXPECT_EQ(L, 0.0f) << "pixel (" << x << ", " << y << ") is in the shadow";
        ++shadowed;
      }
      if (fp.lo == 1.0) {
        EXPECT_NEAR(L, Llit, 1e-6 * Llit) << "pixel (" << x << ", " << y << ") is lit";
        ++open;
      }
    }
  EXPECT_GE(shadowed, 4) << "the shadow covers whole pixels";
  EXPECT_GE(open, 100);
}

// A spot straight down from height 1, cone 25 degrees, falloff 10: inside 15 degrees it is the
// point light of its power (within the noise), and every pixel whose footprint lies wholly
// outside 25 degrees is exactly black. (Footprints are convex: corners inside the cone mean all
// of it is; corners outside by 0.5 degrees mean all of it is, the disc's bulge past a pixel's
// edge being below 0.1 degrees.)
TEST(ReferenceLights, SpotLightIsAPointLightInsideItsConeAndDarkOutside) {
  const dvec3 light(0.1, 1.0, 0.0);
  const double P = 10.0;
  Scene scene = floorScene({{"type", "spot"}, {"position", {light.x, light.y, light.z}}, {"direction", {0, -1, 0}},
                            {"power", {P, P, P}}, {"cone_angle_deg", 25}, {"falloff_angle_deg", 10}});
  ReferenceOptions o;
  o.spp = 64;
  const ReferenceImage img = renderReference(scene, o);
  auto angle = [&](const dvec3& p) { return std::acos(glm::normalize(light - p).y) * 180.0 / kPi; };
  auto L = [&](const dvec3& p) {
    const dvec3 w = light - p;
    const double r2 = glm::dot(w, w);
    return kRho / kPi * P / (4 * kPi) * (w.y / std::sqrt(r2)) / r2;
  };
  int dark = 0, full = 0;
  size_t bad = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) {
      const size_t i = size_t(y) * 16 + x;
      const Footprint a = footprint(*scene.camera, x, y, angle);
      const double Lpix = img.radiance.rgb[3 * i], se = img.stdError.rgb[3 * i];
      if (a.lo > 25.5) {
        EXPECT_EQ(Lpix, 0.0) << "pixel (" << x << ", " << y << ") is outside the cone";
        ++dark;
      }
      if (a.hi < 15.0) {
        const double e = footprint(*scene.camera, x, y, L).mean;
        ++full;
        if (std::abs(Lpix - e) > 5 * se && bad++ < 5)
          ADD_FAILURE() << "pixel (" << x << ", " << y << "): L " << Lpix << ", expected " << e << " +- 5 x " << se;
      }
    }
  EXPECT_EQ(bad, 0u);
  EXPECT_GE(dark, 60);
  EXPECT_GE(full, 4);
}

// A closed unit box of inward walls (rho 0.5) lit only by a point light off its centre:
// the reference's mean radiance over each wall (a 90-degree view from the centre at each wall
// sees that wall and nothing else) against the solver's, the lights' ray-cast first shot
// (4 x 4 points per element) and progressive shooting with exact point-to-polygon rows: B / pi
// of the element each pixel's centre sees. Within 1% per wall: the constant elements (1/8 of a
// side: measured within 0.4%) and the reference's noise (0.2-0.3% of a wall's mean at 128
// spp, checked below 0.4%) together; a wrong light convention (a factor of pi, a missing
// cosine, the spot's intensity) is off by far more.
TEST(ReferenceLights, PointLightInAClosedBoxAgreesWithTheSolverPerWall) {
  nlohmann::json j = nlohmann::json::parse(std::string("{") + testing_support::kUnitRoomMembers + R"(
    "lights": [{"type": "point", "position": [0.35, 0.7, 0.45], "power": [2, 2, 2]}],
    "solver": {"patch_size": 0.25, "element_size": 0.125}})");
  Scene scene = parseScene(j.dump(), "box.json");
  const Geometry g = buildGeometry(scene);
  const EmbreeScene embree(g);
  SolveOptions so;
  so.tolerance = 1e-4;
  so.lightIrradiance = LightIrradiance(scene, g, embree, false).perElement();
  RaycastOptions ro;
  ro.occlusion = false;  // one convex room: nothing blocks anything
  RaycastSource src(g, ro);
  const Solution sol = ProgressiveSolver(scene, g, src, so).solve();
  ASSERT_LT(sol.unshotFraction, 1e-4);

  const dvec3 centre(0.5);
  for (uint32_t s = 0; s < 6; ++s) {
    const dvec3 ahead = 0.5 * (scene.surfaces[s].polygon[0] + scene.surfaces[s].polygon[2]);
    const dvec3 up = std::abs(ahead.y - 0.5) > 0.25 ? dvec3(0, 0, 1) : dvec3(0, 1, 0);
    j["camera"] = cameraJson(centre, ahead, up, 90.0, 16, 16);
    const Scene view = parseScene(j.dump(), "box.json");
    ReferenceOptions o;
    o.spp = 128;
    const ReferenceImage img = renderReference(view, o);
    const Camera& cam = *view.camera;
    const dvec3 fwd = glm::normalize(cam.look_at - cam.position), right = glm::normalize(glm::cross(fwd, cam.up));
    const dvec3 down = -glm::cross(right, fwd);
    double ref = 0.0, bake = 0.0, var = 0.0;
    const size_t n = size_t(cam.width) * cam.height;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const size_t i = size_t(y) * cam.width + x;
        const double a = 2.0 * (x + 0.5) / cam.width - 1, b = 2.0 * (y + 0.5) / cam.height - 1;
        const uint32_t e = embree.firstHit(cam.position, glm::normalize(fwd + a * right + b * down));
        ASSERT_LT(e, g.elements.size());
        ASSERT_EQ(g.elements[e].surface, s);
        ASSERT_EQ(img.surfaces.id[i], int32_t(s));
        ref += img.radiance.rgb[3 * i] / double(n), bake += sol.B[e].x / kPi / double(n);
        var += std::pow(img.stdError.rgb[3 * i] / double(n), 2);
      }
    std::printf("%-6s reference %.5f +- %.5f  solver %.5f  %+.2f%%\n", scene.surfaces[s].name.c_str(), ref,
                std::sqrt(var), bake, 100 * (bake / ref - 1));
    EXPECT_LT(std::sqrt(var), 0.004 * ref) << scene.surfaces[s].name;
    EXPECT_NEAR(bake / ref, 1.0, 0.01) << scene.surfaces[s].name;
  }
}

}  // namespace
