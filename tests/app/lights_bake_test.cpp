// Lights and the effect plan end to end on the default device: run.json's "effects" and
// "lights", the closed-box energy balance of a point light through the whole bake (hemicube
// rows, uniform and adaptive), and the warning for lights that reach nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run_radiosity.h"
#include "unit_room.h"

namespace fs = std::filesystem;

namespace {

// A closed unit room of inward faces (rho 0.5), lit only by `lights`.
std::string room(const std::string& lights) {
  return std::string("{") + testing_support::kUnitRoomMembers + R"(
    "lights": [)" + lights + R"(],
    "camera": {"position": [0.5, 0.5, 0.05], "look_at": [0.5, 0.5, 1], "width": 32, "height": 32},
    "solver": {"hemicube_resolution": 32, "patch_size": 0.25, "element_size": 0.125, "tolerance": 1e-4}})";
}

// Bakes `scene` into a fresh folder `dir`; returns run.json.
nlohmann::json bake(const fs::path& dir, const std::string& scene, const std::string& flags = "") {
  std::ofstream(dir / "scene.json") << scene;
  std::string log;
  EXPECT_EQ(apptest::runRadiosity("bake " + (dir / "scene.json").string() + " --quiet --out " + (dir / "out").string() +
                                      " " + flags,
                                  &log),
            0)
      << log;
  return nlohmann::json::parse(std::ifstream(dir / "out" / "run.json"));
}

}  // namespace

TEST(LightsBake, PointLightInAClosedRoomKeepsItsEnergyAndThePlanSaysWhy) {
  // 2 W per channel from the centre of a closed room: the walls receive all of it (1%), and a
  // converged bake holds sum A B = rho P / (1 - rho) = 2 W (3%: hemicube rows of R = 32). The
  // room is one convex enclosure: the plan skips occlusion and says so.
  for (const char* refinement : {"uniform", "adaptive"}) {
    const fs::path dir = apptest::freshDir(std::string("lights_room_") + refinement, true);
    const nlohmann::json run = bake(dir, room(R"({"type": "point", "position": [0.5, 0.5, 0.5], "power": [2, 2, 2]})"),
                                    std::string("--set solver.refinement=") + refinement);
    ASSERT_TRUE(run.contains("effects")) << run.dump();
    for (const char* effect : {"interreflection", "occlusion", "lights", "specular"})
      EXPECT_TRUE(run["effects"][effect].contains("reason")) << effect;
    EXPECT_TRUE(run["effects"]["lights"]["simulated"].get<bool>());
    EXPECT_FALSE(run["effects"]["occlusion"]["simulated"].get<bool>());
    EXPECT_TRUE(run["effects"]["interreflection"]["simulated"].get<bool>());
    EXPECT_FALSE(run["effects"]["specular"]["simulated"].get<bool>());
    EXPECT_TRUE(run["result"]["converged"].get<bool>());
    EXPECT_EQ(run["lights"]["shadow_rays"], 0) << "no occlusion: no shadow rays";
    EXPECT_NEAR(run["lights"]["received_power"].get<double>(), 6.0, 0.06);
    const auto rows = apptest::readCsv(dir / "out" / "surfaces.csv");
    double sumAB = 0.0;
    for (size_t i = 1; i < rows.size(); ++i) sumAB += std::stod(rows[i][1]) * std::stod(rows[i][2]);
    EXPECT_NEAR(sumAB, 2.0, 0.06) << refinement;
  }
}

TEST(LightsBake, LightsThatReachNothingAreAWarning) {
  // The sun outside a closed room: every wall's back faces it, so the room stays black. The
  // bake still succeeds (a dark room is a valid answer) but says why it is dark.
  const nlohmann::json run =
      bake(apptest::freshDir("lights_sun_outside", true), room(R"({"type": "directional", "direction": [0, -1, 0], "irradiance": [1, 1, 1]})"));
  std::string warnings = run["warnings"].dump();
  EXPECT_NE(warnings.find("the lights reach no surface"), std::string::npos) << warnings;
  EXPECT_TRUE(run["effects"]["occlusion"]["simulated"].get<bool>()) << "the sun shines on the walls' backs";
}

TEST(LightsBake, RasterAndRayCastFirstShotsAgreeAndRunJsonSaysWhich) {
  // A spot in a closed room pointing down past a plate (facing up) that shadows part of the
  // floor: every ray from the light meets some front face, so the surfaces receive the spot's
  // flux. The item-buffer first shot (the default; light_resolution 256) holds that within 0.5%
  // (fixed-point rounding, skirt pixels); the ray-cast one within 2% (4 x 4 points per element
  // quantise the cone's edge and the plate's shadow), and the two agree within 2%. run.json
  // says which method ran, at what resolution, with how many views.
  const std::string scene = room(R"({"type": "spot", "position": [0.5, 0.9, 0.5], "direction": [0.2, -1, 0.1],
      "power": [3, 3, 3], "cone_angle_deg": 50, "falloff_angle_deg": 10})");
  const std::string plate = R"(,
      {"name": "plate", "material": "wall", "polygon": [[0.3,0.5,0.3],[0.3,0.5,0.6],[0.6,0.5,0.6],[0.6,0.5,0.3]]}],)";
  std::string withPlate = scene;
  withPlate.replace(withPlate.find("],\n    \"lights\""), 2, plate);
  const nlohmann::json raster = bake(apptest::freshDir("lights_raster", true), withPlate,
                                     "--set solver.light_resolution=256 --set solver.refinement=uniform");
  const nlohmann::json raycast = bake(apptest::freshDir("lights_raycast", true), withPlate,
                                      "--set solver.light_method=\\\"raycast\\\" --set solver.refinement=uniform");
  EXPECT_EQ(raster["lights"]["method"], "raster");
  EXPECT_EQ(raster["lights"]["resolution"], 256);
  EXPECT_EQ(raster["lights"]["views"], 6);
  EXPECT_EQ(raster["lights"]["shadow_rays"], 0);
  EXPECT_EQ(raycast["lights"]["method"], "raycast");
  EXPECT_FALSE(raycast["lights"].contains("resolution"));
  EXPECT_GT(raycast["lights"]["shadow_rays"].get<int>(), 0) << "the plate can shadow: occlusion is simulated";
  const double a = raster["lights"]["received_power"].get<double>(), b = raycast["lights"]["received_power"].get<double>();
  const double sent = raster["lights"]["power"].get<double>();
  EXPECT_NEAR(a, sent, 0.005 * sent);
  EXPECT_NEAR(b, sent, 0.02 * sent);
  EXPECT_NEAR(a, b, 0.02 * b);
}
