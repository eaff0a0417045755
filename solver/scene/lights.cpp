#include "scene/lights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "scene/setting_table.h"

namespace rad {

namespace {

using namespace scene_json;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

const std::vector<std::pair<std::string, LightType>> kLightTypes = {
    {"point", LightType::Point}, {"spot", LightType::Spot}, {"directional", LightType::Directional}};

// The keys each type takes beside "name" and "type", the first ones required.
struct TypeKeys {
  LightType type;
  std::vector<const char*> required, optional;
};
const TypeKeys kTypeKeys[] = {
    {LightType::Point, {"position", "power"}, {}},
    {LightType::Spot, {"position", "direction", "power"}, {"cone_angle_deg", "falloff_angle_deg"}},
    {LightType::Directional, {"direction", "irradiance"}, {}},
};

const TypeKeys& keysOf(LightType type) {
  return *std::find_if(std::begin(kTypeKeys), std::end(kTypeKeys), [&](const TypeKeys& k) { return k.type == type; });
}

// The light's keys, once: parsing, the unknown-key check, run.json's settings and the docs table.
const std::vector<Setting<Light>>& lightTable() {
  using L = Light;
  using R = Rows<L>;
  static const std::vector<Setting<L>> table = {
      R::custom(
          "name", "string", "printable, non-empty",
          [](const Node& n, L& l) { l.name = string(n); },
          [](const L& l) { return nlohmann::json(l.name); }, "for messages and run.json",
          "`\"light N\"` (its index)"),
      R::choice("type", member(&L::type), kLightTypes,
                "`point`: emits equally in every direction from `position`; `spot`: a point light masked to a "
                "cone around `direction`; `directional`: parallel light along `direction` from outside the "
                "scene (the sun)"),
      R::reals3("position", member(&L::position), Reals{}, "`point`, `spot` (required): where the light is"),
      R::reals3("direction", member(&L::direction), Reals{}, "`spot`, `directional` (required): the way the "
                "light travels (normalised)", {}, ", not zero"),
      R::reals3("power", member(&L::power), Reals{0.0, kInfinity, false, false, "W"},
                "`point`, `spot` (required): radiant flux per channel; intensity I = power / 4π W/sr. A spot "
                "light has the intensity of a point light of this power inside its cone (so it emits less)"),
      R::reals3("irradiance", member(&L::irradiance), Reals{0.0, kInfinity, false, false, "W/m²"},
                "`directional` (required): irradiance per channel on a surface facing the light"),
      R::real("cone_angle_deg", member(&L::cone_angle_deg), Reals{0.0, 180.0, true, false, "degrees"},
              "`spot`: half-angle from `direction` where the intensity reaches zero"),
      R::real("falloff_angle_deg", member(&L::falloff_angle_deg), Reals{0.0, 180.0, false, false, "degrees"},
              "`spot`: width of the smooth (smoothstep) edge inside the cone; full intensity within "
              "`cone_angle_deg` − `falloff_angle_deg`", {}, ", ≤ `cone_angle_deg`"),
  };
  return table;
}

Light parseLight(const Node& n, size_t index) {
  expectObject(n);
  Light l;
  l.jsonPath = n.path;
  l.name = "light " + std::to_string(index);
  parseSettings<Light>(n, lightTable(), l);
  if (controlCharacter(l.name)) n["name"].fail("light name " + quoteName(l.name) + " has a control character");
  const std::string typeName = std::find_if(kLightTypes.begin(), kLightTypes.end(),
                                            [&](const auto& t) { return t.second == l.type; })->first;
  const TypeKeys& keys = keysOf(l.type);
  for (const char* key : keys.required)
    if (!n.value.contains(key)) n.fail("a " + typeName + " light needs the key '" + key + "'");
  for (const auto& item : n.value.items()) {
    const std::string& key = item.key();  // not a structured binding: clang 14 cannot capture one
    if (key == "name" || key == "type") continue;
    const bool known = std::any_of(keys.required.begin(), keys.required.end(), [&](const char* k) { return key == k; }) ||
                       std::any_of(keys.optional.begin(), keys.optional.end(), [&](const char* k) { return key == k; });
    if (!known) n[key].fail("key '" + key + "' does not apply to a " + typeName + " light");
  }
  if (n.value.contains("direction")) {
    if (!(glm::length(l.direction) > 0.0)) n["direction"].fail("expected a non-zero direction, got [0, 0, 0]");
    l.direction = glm::normalize(l.direction);
  }
  if (l.type == LightType::Spot && l.falloff_angle_deg > l.cone_angle_deg)
    n.find("falloff_angle_deg").value_or(n).fail("falloff_angle_deg " + showBound(l.falloff_angle_deg) +
                                                 " must not exceed cone_angle_deg " + showBound(l.cone_angle_deg));
  return l;
}

}  // namespace

std::vector<Light> parseLights(const Node& n) {
  if (!n.value.is_array()) n.fail("expected an array of lights, got " + kind(n.value));
  std::vector<Light> out;
  for (size_t i = 0; i < n.value.size(); ++i) out.push_back(parseLight(n[i], i));
  return out;
}

nlohmann::json lightsJson(const std::vector<Light>& lights) {
  nlohmann::json out = nlohmann::json::array();
  for (const Light& l : lights) {
    nlohmann::json j = writeSettings<Light>(lightTable(), l);
    const TypeKeys& keys = keysOf(l.type);
    nlohmann::json kept = {{"name", j["name"]}, {"type", j["type"]}};
    for (const auto& list : {keys.required, keys.optional})
      for (const char* key : list) kept[key] = j[key];
    out.push_back(kept);
  }
  return out;
}

std::vector<SettingDoc> lightSettingDocs() { return describeSettings<Light>(lightTable()); }

}  // namespace rad
