// A camera by itself, as a scene's "camera" object (`radiosity render --camera FILE`, a saved
// solution's camera), checked by the scene's camera table (scene.cpp).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace rad {

// `camera` read as a scene's "camera" object after `overrides` ("camera.width" = 256); errors
// name `file` and /camera/KEY.
Camera parseCameraJson(const nlohmann::json& camera, const std::string& file,
                       const std::vector<Override>& overrides = {});
// The camera as the scene file writes it.
nlohmann::json cameraJson(const Camera& camera);

}  // namespace rad
