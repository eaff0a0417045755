// The Khronos validation layer over whole bakes on the test device (lavapipe in CI; setup.sh
// installs vulkan-validationlayers): RADIOSITY_VALIDATION=1 (compute/context.cpp) enables the
// layer, which with no debug messenger prints its messages to stdout. Bakes that between them
// use every pipeline (the hemicube item buffers with culling and the patch draw, their skirts,
// the form-factor kernels, a point light's cube and the sun's orthographic view, the camera
// view) must report no validation error, and the loader must show the layer was inserted, so a
// missing layer cannot pass for a clean run.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "app/run_radiosity.h"

namespace fs = std::filesystem;

namespace {

bool layerInstalled() {
  for (const char* d : {"/usr/share/vulkan/explicit_layer.d", "/etc/vulkan/explicit_layer.d",
                        "/usr/local/share/vulkan/explicit_layer.d"})
    if (fs::exists(fs::path(d) / "VkLayer_khronos_validation.json")) return true;
  return false;
}

TEST(Validation, BakesOnTheTestDeviceReportNoValidationErrors) {
  if (!layerInstalled()) GTEST_SKIP() << "VK_LAYER_KHRONOS_validation is not installed (Debian: vulkan-validationlayers)";
  apptest::TempDir tmp("validation");
  for (const char* scene : {"cornell_box.json", "cornell_box_point_light.json", "window_sun.json"}) {
    const std::string out = (tmp.path / scene).string();
    std::string log;
    const int rc = apptest::runRadiosity(std::string("bake ") + RADIOSITY_SCENES_DIR + "/" + scene +
                                             " --device auto --quiet --snapshot-every 0 --out " + out,
                                         &log, "RADIOSITY_VALIDATION=1 VK_LOADER_DEBUG=layer ");
    EXPECT_EQ(rc, 0) << scene << ":\n" << log.substr(0, 4000);
    EXPECT_NE(log.find("Insert instance layer \"VK_LAYER_KHRONOS_validation\""), std::string::npos)
        << scene << ": the loader did not insert the validation layer";
    const size_t error = log.find("Validation Error");
    EXPECT_EQ(error, std::string::npos) << scene << ": " << log.substr(error == std::string::npos ? 0 : error, 1500);
  }
}

}  // namespace
