// The bake of a scene lit by a point light (its first shot through the default raster item
// buffers, hemicube rows, the adaptive display) against `radiosity reference`, through the
// commands end to end: bake, reference, compare --json. Default device (lavapipe here).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run_radiosity.h"
#include "unit_room.h"

TEST(ReferenceLights, BakeOfAPointLitRoomMatchesTheReferencePerSurface) {
  // A closed unit room (rho 0.5) lit only by a point light off centre, seen from inside by a
  // 48 x 48 camera. Each surface's mean luminance over its interior pixels in the bake's image
  // within 3% of the reference's (64 spp: its noise on a surface's mean is about 0.3%).
  // Measured on lavapipe: the bake 0.6-2.1% below, the same with R = 128, raycast form factors
  // or light_method raycast, so it is the bake's display of its elements seen from this
  // camera, not the light (tests/solver/reference_lights_test.cpp: elements against the
  // reference within 0.4%). A reference that ignored the light would be black; one with another
  // convention (power / pi, no cosine) off by far more than 3%.
  const std::string scene = std::string("{") + testing_support::kUnitRoomMembers + R"(
    "lights": [{"name": "bulb", "type": "point", "position": [0.35, 0.7, 0.45], "power": [2, 2, 2]}],
    "camera": {"position": [0.5, 0.5, 0.05], "look_at": [0.5, 0.5, 1], "fov_y_deg": 100, "width": 48, "height": 48},
    "solver": {"hemicube_resolution": 32, "patch_size": 0.25, "element_size": 0.125, "tolerance": 1e-4}})";
  apptest::TempDir tmp("reference_lights");
  const auto dir = tmp.path;
  std::ofstream(dir / "room.json") << scene;
  std::string log;
  ASSERT_EQ(apptest::runRadiosity("bake " + (dir / "room.json").string() + " --quiet --out " + (dir / "bake").string(), &log), 0)
      << log;
  ASSERT_EQ(apptest::runRadiosity("reference " + (dir / "room.json").string() + " --quiet --spp 64 --out " +
                                      (dir / "ref").string(),
                                  &log),
            0)
      << log;
  const nlohmann::json meta = nlohmann::json::parse(std::ifstream(dir / "ref" / "reference.json"));
  EXPECT_EQ(meta["lights"], nlohmann::json::array({"bulb"}));
  EXPECT_GT(meta["lit_pixels"].get<int>(), 48 * 48 * 9 / 10);
  ASSERT_EQ(apptest::runRadiosity("compare " + (dir / "bake" / "radiance.exr").string() + " " + (dir / "ref").string() +
                                      " --json " + (dir / "compare.json").string(),
                                  &log),
            0)
      << log;
  const nlohmann::json cmp = nlohmann::json::parse(std::ifstream(dir / "compare.json"));
  ASSERT_EQ(cmp["surfaces"].size(), 5u) << "the camera sees every wall but the one behind it";
  for (const auto& s : cmp["surfaces"]) {
    std::printf("%-6s %5d px  bake %.5f  reference %.5f  %+.2f%%\n", s["name"].get<std::string>().c_str(),
                s["pixels"].get<int>(), s["mean_image"].get<double>(), s["mean_reference"].get<double>(),
                100 * s["rel_error"].get<double>());
    EXPECT_GT(s["pixels"].get<int>(), 100) << s["name"];
    EXPECT_NEAR(s["rel_error"].get<double>(), 0.0, 0.03) << s["name"];
  }
}
