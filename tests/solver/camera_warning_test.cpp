// A camera that sees only back faces (outside a closed room of one-sided polygons) warns, from
// sceneWarnings (mesh/diagnostics.h); the shipped Cornell camera, looking in through the open
// side, does not.
#include <gtest/gtest.h>

#include <algorithm>

#include "mesh/diagnostics.h"
#include "scene/scene.h"
#include "test_support.h"

namespace {

bool warnsAboutCamera(const rad::Scene& scene) {
  const std::vector<std::string> w = rad::sceneWarnings(scene);
  return std::any_of(w.begin(), w.end(), [](const std::string& s) {
    return s.find("/camera: the camera sees only back faces") != std::string::npos;
  });
}

TEST(CameraWarning, CameraOutsideAClosedBoxWarns) {
  // The unit box of closed_box.json (its faces point inwards), seen from outside.
  const nlohmann::json camera = {{"position", {0.5, 0.5, -2.0}}, {"look_at", {0.5, 0.5, 0.5}}};
  const rad::Scene outside = rad::loadScene(testing_support::scenePath("closed_box.json"), {{"camera", camera}});
  EXPECT_TRUE(warnsAboutCamera(outside));
  const nlohmann::json inside = {{"position", {0.5, 0.5, 0.1}}, {"look_at", {0.5, 0.5, 0.9}}};
  EXPECT_FALSE(warnsAboutCamera(rad::loadScene(testing_support::scenePath("closed_box.json"), {{"camera", inside}})));
}

TEST(CameraWarning, ShippedCornellCameraDoesNotWarn) {
  EXPECT_FALSE(warnsAboutCamera(rad::loadScene(testing_support::scenePath("cornell_box.json"))));
}

TEST(CameraWarning, CornellCameraTurnedAroundSeesNothingAndDoesNotWarn) {
  // Looking away from every surface: no hits at all, so nothing seen from behind either.
  const nlohmann::json away = {{"position", {278, 273, -800}}, {"look_at", {278, 273, -1600}}};
  EXPECT_FALSE(warnsAboutCamera(rad::loadScene(testing_support::scenePath("cornell_box.json"), {{"camera", away}})));
}

}  // namespace
