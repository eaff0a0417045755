// Internal to solver/scene/: the scene file's "lights" array (docs/scene-format.md, Lights).
#pragma once
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.h"
#include "scene/scene_json.h"

namespace rad {

// Parses and validates "lights": each light an object of the light table's keys, with the keys
// its type needs and none that it ignores. Throws InputError naming the JSON path.
std::vector<Light> parseLights(const scene_json::Node& lights);
// The lights after defaults, as run.json's "settings" records them.
nlohmann::json lightsJson(const std::vector<Light>& lights);

}  // namespace rad
